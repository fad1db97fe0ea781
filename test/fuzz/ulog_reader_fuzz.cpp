// The ULog reader (lib/ulog/ulog_reader: omnindt-ulog, the scenario tests' FlightLog): a whole
// file from arbitrary bytes, then what the tools do with it: every info and parameter as text
// and number, every subscription's format flattened and each sample's columns read where the
// sample is long enough for them. Checked: valid_bytes never exceeds the input, and a column
// lies inside its format's size.

#include <cstdint>
#include <string>
#include <vector>

#include "ulog/ulog_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  ulog::Reader reader;
  if (const omnindt::Status parsed = reader.parse(data, size); !parsed) {
    if (parsed.error().empty()) __builtin_trap();
    return 0;
  }
  if (reader.valid_bytes() > size) __builtin_trap();
  for (const ulog::KeyValue &kv : reader.infos()) {
    (void)kv.as_string();
    (void)kv.as_double();
  }
  for (const ulog::KeyValue &kv : reader.parameters()) {
    (void)kv.as_string();
    (void)kv.as_double();
  }
  for (const auto &[name, values] : reader.multi_infos()) {
    for (const ulog::KeyValue &kv : values) (void)kv.as_string();
  }
  for (const auto &[id, sub] : reader.subscriptions()) {
    const omnindt::Expected<std::vector<ulog::Column>> flattened = reader.flatten(sub.message_name);
    if (!flattened) continue;
    const std::vector<ulog::Column> &columns = flattened.value();
    const size_t format_size = reader.format_size(sub.message_name);
    for (const ulog::Column &c : columns) {
      if (c.offset + ulog::Reader::primitive_size(c.type) > format_size) __builtin_trap();
    }
    for (const std::vector<uint8_t> &sample : sub.samples) {
      for (const ulog::Column &c : columns) {
        if (c.offset + ulog::Reader::primitive_size(c.type) > sample.size()) break;
        (void)ulog::Reader::format_value(c.type, sample.data() + c.offset);
        (void)ulog::Reader::value_as_double(c.type, sample.data() + c.offset);
      }
    }
  }
  return 0;
}
