// omnindt-ulog: inspect a ULog file (info, params, topics) or export a topic as CSV with one
// column per primitive field (arrays as "xyz[0]", nested as "inner.a", like pyulog's ulog2csv).

#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "ulog/ulog_reader.hpp"

namespace {

constexpr const char *kUsage =
    "usage: omnindt-ulog info <file>\n"
    "       omnindt-ulog params <file>\n"
    "       omnindt-ulog topics <file>\n"
    "       omnindt-ulog csv <file> [topic [multi_id]]   (no topic: <file stem>_<topic>_<multi_id>.csv each)\n";

const char *level_name(uint8_t level) {
  static const char *kNames[] = {"EMERG", "ALERT", "CRIT", "ERROR", "WARN", "NOTICE", "INFO", "DEBUG"};
  return level >= '0' && level <= '7' ? kNames[level - '0'] : "?";
}

uint64_t sample_ts(const std::vector<uint8_t> &s) {
  uint64_t t = 0;
  if (s.size() >= 8) std::memcpy(&t, s.data(), 8);
  return t;
}

int cmd_info(const ulog::Reader &r, const std::string &path) {
  std::printf("file: %s\n", path.c_str());
  std::printf("format version: %u, start: %" PRIu64 " us, messages: %zu, bytes: %zu%s\n", r.version(),
              r.start_timestamp(), r.message_count(), r.valid_bytes(), r.truncated() ? " (truncated tail ignored)" : "");
  std::printf("flag bits: %s, compat[0]=0x%02x incompat[0]=0x%02x\n", r.has_flag_bits() ? "yes" : "no",
              r.compat_flags()[0], r.incompat_flags()[0]);
  std::printf("message types:");
  for (const auto &[t, n] : r.message_type_counts()) std::printf(" %c=%zu", t, n);
  std::printf("\ninfo:\n");
  for (const ulog::KeyValue &kv : r.infos()) std::printf("  %s (%s): %s\n", kv.name.c_str(), kv.type.c_str(), kv.as_string().c_str());
  for (const auto &[name, list] : r.multi_infos()) {
    std::printf("  %s (multi, %zu): %zu bytes\n", name.c_str(), list.size(), list.empty() ? 0 : list.front().value.size());
  }
  uint64_t t0 = UINT64_MAX, t1 = 0;
  for (const auto &[id, s] : r.subscriptions()) {
    if (s.samples.empty()) continue;
    t0 = std::min(t0, sample_ts(s.samples.front()));
    t1 = std::max(t1, sample_ts(s.samples.back()));
  }
  std::printf("formats: %zu, parameters: %zu (%zu changes in flight), default parameters: %zu\n", r.formats().size(),
              r.parameters().size(), r.parameter_changes(), r.default_parameters().size());
  std::printf("subscriptions: %zu", r.subscriptions().size());
  if (t1 >= t0 && t0 != UINT64_MAX) std::printf(", data from %.6f s to %.6f s", static_cast<double>(t0) * 1e-6, static_cast<double>(t1) * 1e-6);
  uint64_t drop_ms = 0;
  for (const ulog::Dropout &d : r.dropouts()) drop_ms += d.duration_ms;
  std::printf("\ndropouts: %zu (%" PRIu64 " ms), sync messages: %zu\n", r.dropouts().size(), drop_ms, r.sync_count());
  std::printf("logged messages: %zu\n", r.logged().size());
  for (const ulog::LoggedString &l : r.logged()) {
    std::printf("  %.6f %-6s %s\n", static_cast<double>(l.timestamp) * 1e-6, level_name(l.level), l.text.c_str());
  }
  for (const std::string &w : r.warnings()) std::printf("warning: %s\n", w.c_str());
  return 0;
}

int cmd_params(const ulog::Reader &r) {
  for (const ulog::KeyValue &kv : r.parameters()) std::printf("%s %s %s\n", kv.name.c_str(), kv.type.c_str(), kv.as_string().c_str());
  return 0;
}

int cmd_topics(const ulog::Reader &r) {
  std::printf("%-36s %5s %6s %8s %9s\n", "topic", "multi", "msg_id", "samples", "rate(Hz)");
  for (const auto &[id, s] : r.subscriptions()) {
    double rate = 0;
    if (s.samples.size() >= 2) {
      const double dt = static_cast<double>(sample_ts(s.samples.back()) - sample_ts(s.samples.front())) * 1e-6;
      if (dt > 0) rate = static_cast<double>(s.samples.size() - 1) / dt;
    }
    std::printf("%-36s %5u %6u %8zu %9.2f\n", s.message_name.c_str(), s.multi_id, s.msg_id, s.samples.size(), rate);
  }
  return 0;
}

omnindt::Status write_csv(const ulog::Reader &r, const ulog::LoggedSubscription &s, std::ostream &out) {
  const omnindt::Expected<std::vector<ulog::Column>> flattened = r.flatten(s.message_name);
  if (!flattened) return omnindt::Status::failure(flattened.error());
  const std::vector<ulog::Column> &cols = flattened.value();
  for (size_t i = 0; i < cols.size(); ++i) out << (i ? "," : "") << cols[i].name;
  out << '\n';
  for (const std::vector<uint8_t> &sample : s.samples) {
    for (size_t i = 0; i < cols.size(); ++i) {
      if (i) out << ',';
      // Trailing padding is not logged, so every real field is inside the sample.
      if (cols[i].offset + ulog::Reader::primitive_size(cols[i].type) <= sample.size()) {
        out << ulog::Reader::format_value(cols[i].type, sample.data() + cols[i].offset);
      }
    }
    out << '\n';
  }
  return omnindt::Status::success();
}

int cmd_csv(const ulog::Reader &r, const std::string &path, int argc, char **argv) {
  if (argc >= 4) {
    const std::string topic = argv[3];
    const long multi = argc >= 5 ? std::strtol(argv[4], nullptr, 10) : 0;
    const ulog::LoggedSubscription *s = r.subscription(topic, static_cast<uint8_t>(multi));
    if (s == nullptr) {
      std::fprintf(stderr, "omnindt-ulog: no topic '%s' instance %ld in %s\n", topic.c_str(), multi, path.c_str());
      return 1;
    }
    if (const omnindt::Status written = write_csv(r, *s, std::cout); !written) {
      std::fprintf(stderr, "omnindt-ulog: %s\n", written.error().c_str());
      return 1;
    }
    return 0;
  }
  std::string stem = path;
  if (stem.size() > 4 && stem.compare(stem.size() - 4, 4, ".ulg") == 0) stem.resize(stem.size() - 4);
  for (const auto &[id, s] : r.subscriptions()) {
    const std::string out_path = stem + "_" + s.message_name + "_" + std::to_string(s.multi_id) + ".csv";
    std::ofstream out(out_path);
    const omnindt::Status written = out ? write_csv(r, s, out) : omnindt::Status::failure("cannot write");
    if (!written) {
      std::fprintf(stderr, "omnindt-ulog: %s: %s\n", out_path.c_str(), written.error().c_str());
      return 1;
    }
    std::printf("%s\n", out_path.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char **argv) {
  if (argc < 3) {
    std::fputs(kUsage, stderr);
    return 2;
  }
  const std::string cmd = argv[1], path = argv[2];
  if (cmd != "info" && cmd != "params" && cmd != "topics" && cmd != "csv") {
    std::fputs(kUsage, stderr);
    return 2;
  }
  ulog::Reader reader;
  if (const omnindt::Status loaded = reader.load_file(path); !loaded) {
    std::fprintf(stderr, "omnindt-ulog: %s: %s\n", path.c_str(), loaded.error().c_str());
    return 1;
  }
  if (cmd == "info") return cmd_info(reader, path);
  if (cmd == "params") return cmd_params(reader);
  if (cmd == "topics") return cmd_topics(reader);
  return cmd_csv(reader, path, argc, argv);
}
