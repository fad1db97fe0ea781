#pragma once
// ULog reader: parses a whole file (version 1, docs.px4.io "ULog File Format") into formats,
// info, parameters, subscriptions with their data, logged text, dropouts and sync markers.
// Tolerant: a truncated tail ends parsing at the last complete message (flagged, not an error),
// unknown message types are skipped as the spec requires. Keeps everything in memory.

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "util/Expected.hpp"

namespace ulog {

struct FormatField {
  std::string type;    // primitive ("float") or a nested format name
  int array_size{0};   // 0: scalar
  std::string name;
};

struct Format {
  std::string name;
  std::vector<FormatField> fields;
};

// An info / parameter value: key "type name", raw little-endian bytes.
struct KeyValue {
  std::string type;  // e.g. "char[7]", "int32_t", "float"
  std::string name;
  std::vector<uint8_t> value;
  std::string as_string() const;  // char arrays as text, numbers formatted
  double as_double() const;       // numbers; NaN for anything else
};

struct DefaultParameter {
  uint8_t default_types{0};
  KeyValue kv;
};

struct LoggedSubscription {
  uint16_t msg_id{0};
  uint8_t multi_id{0};
  std::string message_name;
  std::vector<std::vector<uint8_t>> samples;  // payloads of the 'D' messages (msg_id stripped)
};

struct LoggedString {
  uint8_t level{0};      // ASCII '0'..'7'
  int32_t tag{-1};       // 'C' messages only
  uint64_t timestamp{0};
  std::string text;
};

struct Dropout {
  uint16_t duration_ms{0};
  uint64_t after_timestamp{0};  // timestamp of the last data sample before the gap
};

// A primitive leaf of a flattened format: "xyz[0]", "inner.a", ...
struct Column {
  std::string name;
  std::string type;  // primitive type
  size_t offset{0};
};

class Reader {
 public:
  omnindt::Status load_file(const std::string &path);
  // Parses a buffer. Fails only if it is not a ULog file at all (bad magic or shorter than the
  // header); a cut or damaged tail is reported through truncated() and warnings().
  omnindt::Status parse(const uint8_t *data, size_t size);

  uint8_t version() const { return version_; }
  uint64_t start_timestamp() const { return start_timestamp_; }
  const uint8_t *compat_flags() const { return compat_; }
  const uint8_t *incompat_flags() const { return incompat_; }
  bool has_flag_bits() const { return has_flag_bits_; }

  const std::map<std::string, Format> &formats() const { return formats_; }
  const std::vector<KeyValue> &infos() const { return infos_; }
  const KeyValue *info(const std::string &name) const;
  // 'M' messages, continued ones concatenated: name -> list of values.
  const std::map<std::string, std::vector<KeyValue>> &multi_infos() const { return multi_infos_; }
  // Last value of each parameter ('P' in definitions and data), in file order of first appearance.
  const std::vector<KeyValue> &parameters() const { return parameters_; }
  const KeyValue *parameter(const std::string &name) const;
  size_t parameter_changes() const { return parameter_changes_; }  // 'P' messages in the data section
  const std::vector<DefaultParameter> &default_parameters() const { return default_parameters_; }
  const std::map<uint16_t, LoggedSubscription> &subscriptions() const { return subscriptions_; }
  // The subscription of a message name and multi id, or nullptr.
  const LoggedSubscription *subscription(const std::string &name, uint8_t multi_id = 0) const;
  const std::vector<LoggedString> &logged() const { return logged_; }
  const std::vector<Dropout> &dropouts() const { return dropouts_; }
  size_t sync_count() const { return sync_count_; }

  bool truncated() const { return truncated_; }
  size_t valid_bytes() const { return valid_bytes_; }   // up to the end of the last complete message
  size_t message_count() const { return message_count_; }
  const std::map<char, size_t> &message_type_counts() const { return type_counts_; }
  const std::vector<std::string> &warnings() const { return warnings_; }

  // Size of one element of a type (primitive or format), 0 if unknown.
  size_t type_size(const std::string &type) const;
  // Size of a format's full struct (every field, padding included).
  size_t format_size(const std::string &format) const { return type_size(format); }
  // Primitive leaves of a format, recursively, arrays expanded ("a[0]"), nested joined with '.',
  // _padding fields skipped (pyulog / ulog2csv naming).
  omnindt::Expected<std::vector<Column>> flatten(const std::string &format) const;

  // One primitive value as text (floats with enough digits to round-trip), or as a double.
  static std::string format_value(const std::string &type, const uint8_t *p);
  static double value_as_double(const std::string &type, const uint8_t *p);
  static size_t primitive_size(const std::string &type);
  // Parses "type[n] name;..." (the part after "name:" in an 'F' message).
  static omnindt::Expected<std::vector<FormatField>> parse_fields(const std::string &text);

 private:
  bool parse_message(uint8_t type, const uint8_t *p, size_t n, bool in_data);
  bool parse_key(const uint8_t *p, size_t n, size_t key_len, KeyValue &kv);
  omnindt::Status flatten_into(const std::string &format, const std::string &prefix, size_t base, int depth,
                               std::vector<Column> &out) const;
  void warn(const std::string &w);

  uint8_t version_{0};
  uint64_t start_timestamp_{0};
  uint8_t compat_[8]{};
  uint8_t incompat_[8]{};
  bool has_flag_bits_{false};
  std::map<std::string, Format> formats_;
  std::vector<KeyValue> infos_;
  std::map<std::string, std::vector<KeyValue>> multi_infos_;
  std::vector<KeyValue> parameters_;
  size_t parameter_changes_{0};
  std::vector<DefaultParameter> default_parameters_;
  std::map<uint16_t, LoggedSubscription> subscriptions_;
  std::vector<LoggedString> logged_;
  std::vector<Dropout> dropouts_;
  size_t sync_count_{0};
  uint64_t last_data_timestamp_{0};
  bool truncated_{false};
  size_t valid_bytes_{0};
  size_t message_count_{0};
  std::map<char, size_t> type_counts_;
  std::vector<std::string> warnings_;
};

}  // namespace ulog
