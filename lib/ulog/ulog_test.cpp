// ULog writer/reader tests: byte-level conformance with the spec, round trips of every field
// type, arrays and nested formats, truncated files, a slow sink, and a killed writer process.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <thread>

#include "platform/time.hpp"
#include "ulog/ulog_formats.hpp"
#include "ulog/ulog_reader.hpp"
#include "ulog/log.hpp"
#include "ulog/ulog_writer.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/cpuload.hpp"
#include "uorb/topics/log_message.hpp"
#include "uorb/topics/uorb_topics.hpp"

namespace {

using namespace ulog;

// Collects what the writer thread writes; optionally slow, like a stalled SD card.
class MemorySink final : public Sink {
 public:
  explicit MemorySink(std::chrono::microseconds delay = {}) : delay_(delay) {}
  bool write(const uint8_t *data, size_t size) override {
    if (delay_.count() > 0) std::this_thread::sleep_for(delay_);
    std::lock_guard<std::mutex> lock(m_);
    bytes_.insert(bytes_.end(), data, data + size);
    ++writes_;
    return true;
  }
  bool sync() override { return true; }
  void close() override {}
  std::vector<uint8_t> bytes() const {
    std::lock_guard<std::mutex> lock(m_);
    return bytes_;
  }

 private:
  std::chrono::microseconds delay_;
  mutable std::mutex m_;
  std::vector<uint8_t> bytes_;
  size_t writes_{0};
};

// The file must read as a whole: every message intact, no cut tail, no warning (what pyulog and
// Flight Review need), and each sample of "t" carries its own seq-derived pattern.
void expect_intact(const Reader &r, size_t blob_bytes) {
  EXPECT_TRUE(r.warnings().empty()) << r.warnings().front();
  EXPECT_FALSE(r.truncated());
  const LoggedSubscription *sub = r.subscription("t");
  ASSERT_NE(sub, nullptr);
  uint32_t prev = 0;
  for (size_t i = 0; i < sub->samples.size(); ++i) {
    const std::vector<uint8_t> &s = sub->samples[i];
    ASSERT_EQ(s.size(), 12 + blob_bytes) << "sample " << i;
    uint32_t seq = 0;
    std::memcpy(&seq, s.data() + 8, 4);
    if (i > 0) {
      ASSERT_GT(seq, prev) << "sample " << i;
    }
    for (size_t k = 0; k < blob_bytes; ++k) ASSERT_EQ(s[12 + k], static_cast<uint8_t>(seq * 7 + k)) << "sample " << i;
    prev = seq;
  }
}

void fill_sample(std::vector<uint8_t> &s, uint32_t seq) {
  const uint64_t ts = 1000 + seq;
  std::memcpy(s.data(), &ts, 8);
  std::memcpy(s.data() + 8, &seq, 4);
  for (size_t k = 12; k < s.size(); ++k) s[k] = static_cast<uint8_t>(seq * 7 + (k - 12));
}

// Runs a writer on a MemorySink, returns the bytes after stop().
template <typename F>
std::vector<uint8_t> write_log(F &&fill, LogWriter::Options opt = {}, std::chrono::microseconds delay = {}) {
  auto sink = std::make_unique<MemorySink>(delay);
  MemorySink *raw = sink.get();
  LogWriter w(opt);
  EXPECT_TRUE(w.start(std::move(sink), 1234567));
  fill(w);
  w.stop();
  return raw->bytes();
}

template <typename T>
void put(std::vector<uint8_t> &v, T x) {
  const auto *p = reinterpret_cast<const uint8_t *>(&x);
  v.insert(v.end(), p, p + sizeof(T));
}
template <typename T>
T at(const std::vector<uint8_t> &v, size_t off) {
  T x;
  std::memcpy(&x, v.data() + off, sizeof(T));
  return x;
}

// A message walked by hand (independent of Reader).
struct RawMsg {
  uint16_t size;
  char type;
  std::vector<uint8_t> payload;
};
std::vector<RawMsg> split(const std::vector<uint8_t> &f) {
  std::vector<RawMsg> out;
  size_t pos = 16;
  while (pos + 3 <= f.size()) {
    RawMsg m{at<uint16_t>(f, pos), static_cast<char>(f[pos + 2]), {}};
    if (pos + 3 + m.size > f.size()) break;
    m.payload.assign(f.begin() + static_cast<long>(pos) + 3, f.begin() + static_cast<long>(pos) + 3 + m.size);
    out.push_back(std::move(m));
    pos += 3 + m.size;
  }
  return out;
}
std::string str(const std::vector<uint8_t> &v, size_t from = 0, size_t n = std::string::npos) {
  n = std::min(n, v.size() - from);
  return std::string(v.begin() + static_cast<long>(from), v.begin() + static_cast<long>(from + n));
}

TEST(ULogFormat, HeaderAndEveryMessageByteExact) {
  const std::vector<uint8_t> f = write_log([](LogWriter &w) {
    w.write_flag_bits(kCompatFlag0DefaultParameters, 0);
    w.write_format("pt", "uint64_t timestamp;float[2] xy;uint8_t[4] _padding0;");
    w.write_info_string("sys_name", "omnindt");
    w.write_info_int32("sys_autostart", 4100);
    w.write_info_multi("boot", "abc", false);
    w.write_info_multi("boot", "de", true);
    w.write_parameter_int32("SYS_AUTOSTART", 4100);
    w.write_parameter_float("LM_INTERVAL", 0.5f);
    w.write_parameter_default_float("LM_INTERVAL", 0.25f, kDefaultSystem);
    EXPECT_TRUE(w.write_add_logged(1, 7, "pt"));
    const uint8_t payload[16] = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16};
    EXPECT_TRUE(w.write_data(7, payload, sizeof(payload)));
    EXPECT_TRUE(w.write_logging(LogLevel::Info, 42, "hello"));
    EXPECT_TRUE(w.write_logging_tagged(LogLevel::Warning, 3, 43, "tag"));
    EXPECT_TRUE(w.write_sync());
  });
  // File header: magic, version 1, timestamp little endian.
  ASSERT_GE(f.size(), 16u);
  const uint8_t magic[] = {'U', 'L', 'o', 'g', 0x01, 0x12, 0x35, 0x01};
  EXPECT_EQ(0, std::memcmp(f.data(), magic, 8));
  EXPECT_EQ(at<uint64_t>(f, 8), 1234567u);
  const auto m = split(f);
  ASSERT_EQ(m.size(), 14u);
  size_t total = 16;
  for (const RawMsg &x : m) total += 3 + x.size;
  EXPECT_EQ(total, f.size()) << "messages must tile the file exactly";
  // 'B' first, 40 bytes: compat[8], incompat[8], appended_offsets[3].
  EXPECT_EQ(m[0].type, 'B');
  ASSERT_EQ(m[0].size, 40);
  EXPECT_EQ(m[0].payload[0], 0x01);
  for (size_t i = 1; i < 40; ++i) EXPECT_EQ(m[0].payload[i], 0) << i;
  // 'F': "name:fields".
  EXPECT_EQ(m[1].type, 'F');
  EXPECT_EQ(str(m[1].payload), "pt:uint64_t timestamp;float[2] xy;uint8_t[4] _padding0;");
  // 'I': key_len, "type name", value.
  EXPECT_EQ(m[2].type, 'I');
  EXPECT_EQ(m[2].payload[0], std::string("char[7] sys_name").size());
  EXPECT_EQ(str(m[2].payload, 1, m[2].payload[0]), "char[7] sys_name");
  EXPECT_EQ(str(m[2].payload, 1 + m[2].payload[0]), "omnindt");
  EXPECT_EQ(str(m[3].payload, 1, m[3].payload[0]), "int32_t sys_autostart");
  EXPECT_EQ(at<int32_t>(m[3].payload, 1 + m[3].payload[0]), 4100);
  EXPECT_EQ(m[3].size, 1 + 21 + 4);
  // 'M': is_continued, key_len, key, value.
  EXPECT_EQ(m[4].type, 'M');
  EXPECT_EQ(m[4].payload[0], 0);
  EXPECT_EQ(str(m[4].payload, 2, m[4].payload[1]), "char[3] boot");
  EXPECT_EQ(m[5].payload[0], 1);
  // 'P'.
  EXPECT_EQ(m[6].type, 'P');
  EXPECT_EQ(str(m[6].payload, 1, m[6].payload[0]), "int32_t SYS_AUTOSTART");
  EXPECT_EQ(at<int32_t>(m[6].payload, 1 + m[6].payload[0]), 4100);
  EXPECT_EQ(str(m[7].payload, 1, m[7].payload[0]), "float LM_INTERVAL");
  EXPECT_EQ(at<float>(m[7].payload, 1 + m[7].payload[0]), 0.5f);
  // 'Q': default_types, key_len, key, value.
  EXPECT_EQ(m[8].type, 'Q');
  EXPECT_EQ(m[8].payload[0], kDefaultSystem);
  EXPECT_EQ(str(m[8].payload, 2, m[8].payload[1]), "float LM_INTERVAL");
  EXPECT_EQ(at<float>(m[8].payload, 2 + m[8].payload[1]), 0.25f);
  // 'A': multi_id, msg_id (LE), name.
  EXPECT_EQ(m[9].type, 'A');
  EXPECT_EQ(m[9].size, 1 + 2 + 2);
  EXPECT_EQ(m[9].payload[0], 1);
  EXPECT_EQ(at<uint16_t>(m[9].payload, 1), 7);
  EXPECT_EQ(str(m[9].payload, 3), "pt");
  // 'D': msg_id, payload.
  EXPECT_EQ(m[10].type, 'D');
  EXPECT_EQ(m[10].size, 2 + 16);
  EXPECT_EQ(at<uint16_t>(m[10].payload, 0), 7);
  EXPECT_EQ(m[10].payload[2], 1);
  EXPECT_EQ(m[10].payload[17], 16);
  // 'L': level as ASCII digit, timestamp, text.
  EXPECT_EQ(m[11].type, 'L');
  EXPECT_EQ(m[11].payload[0], '6');
  EXPECT_EQ(at<uint64_t>(m[11].payload, 1), 42u);
  EXPECT_EQ(str(m[11].payload, 9), "hello");
  // 'C': level, tag, timestamp, text.
  EXPECT_EQ(m[12].type, 'C');
  EXPECT_EQ(m[12].payload[0], '4');
  EXPECT_EQ(at<uint16_t>(m[12].payload, 1), 3);
  EXPECT_EQ(at<uint64_t>(m[12].payload, 3), 43u);
  EXPECT_EQ(str(m[12].payload, 11), "tag");
  // 'S': the sync magic.
  EXPECT_EQ(m[13].type, 'S');
  ASSERT_EQ(m[13].size, 8);
  EXPECT_EQ(0, std::memcmp(m[13].payload.data(), kSyncMagic, 8));

  // The reader agrees.
  Reader r;
  const omnindt::Status parsed = r.parse(f.data(), f.size());
  ASSERT_TRUE(parsed.ok()) << parsed.error();
  EXPECT_FALSE(r.truncated());
  EXPECT_TRUE(r.warnings().empty()) << r.warnings().front();
  EXPECT_EQ(r.start_timestamp(), 1234567u);
  ASSERT_NE(r.info("sys_name"), nullptr);
  EXPECT_EQ(r.info("sys_name")->as_string(), "omnindt");
  EXPECT_EQ(r.info("sys_autostart")->as_double(), 4100);
  ASSERT_EQ(r.multi_infos().at("boot").size(), 1u);
  EXPECT_EQ(r.multi_infos().at("boot")[0].as_string(), "abcde");
  EXPECT_EQ(r.parameter("LM_INTERVAL")->as_double(), 0.5);
  EXPECT_EQ(r.default_parameters().size(), 1u);
  ASSERT_NE(r.subscription("pt", 1), nullptr);
  EXPECT_EQ(r.subscription("pt", 1)->samples.size(), 1u);
  ASSERT_EQ(r.logged().size(), 2u);
  EXPECT_EQ(r.logged()[1].tag, 3);
  EXPECT_EQ(r.sync_count(), 1u);
}

// Every primitive type, scalar and array, through the writer and back.
TEST(ULogRoundTrip, EveryFieldTypeAndArrays) {
  const std::string fields =
      "uint64_t timestamp;int8_t i8;uint8_t u8;int16_t i16;uint16_t u16;int32_t i32;uint32_t u32;int64_t i64;"
      "float f;double d;bool b;char c;int16_t[3] ai16;double[2] ad;char[5] text;bool[2] ab;";
  std::vector<std::vector<uint8_t>> samples;
  for (int k = 0; k < 3; ++k) {
    std::vector<uint8_t> s;
    put<uint64_t>(s, 1000u + static_cast<uint64_t>(k));
    put<int8_t>(s, static_cast<int8_t>(-128 + k));
    put<uint8_t>(s, static_cast<uint8_t>(255 - k));
    put<int16_t>(s, static_cast<int16_t>(-32768 + k));
    put<uint16_t>(s, static_cast<uint16_t>(65535 - k));
    put<int32_t>(s, INT32_MIN + k);
    put<uint32_t>(s, UINT32_MAX - static_cast<uint32_t>(k));
    put<int64_t>(s, INT64_MIN + k);
    put<float>(s, 3.1415927f * static_cast<float>(k + 1));
    put<double>(s, -2.718281828459045 * (k + 1));
    put<uint8_t>(s, static_cast<uint8_t>(k % 2));
    put<char>(s, static_cast<char>('a' + k));
    for (int i = 0; i < 3; ++i) put<int16_t>(s, static_cast<int16_t>(i * 1000 - k));
    put<double>(s, 1e-300);
    put<double>(s, 1e300 * k);
    for (char ch : std::string("omni ")) put<char>(s, ch);
    put<uint8_t>(s, 1);
    put<uint8_t>(s, 0);
    samples.push_back(s);
  }
  const auto f = write_log([&](LogWriter &w) {
    w.write_flag_bits(0, 0);
    w.write_format("all_types", fields);
    w.write_add_logged(0, 0, "all_types");
    for (const auto &s : samples) EXPECT_TRUE(w.write_data(0, s.data(), s.size()));
  });
  Reader r;
  const omnindt::Status parsed = r.parse(f.data(), f.size());
  ASSERT_TRUE(parsed.ok()) << parsed.error();
  EXPECT_EQ(r.type_size("all_types"), samples[0].size());
  const LoggedSubscription *sub = r.subscription("all_types");
  ASSERT_NE(sub, nullptr);
  ASSERT_EQ(sub->samples.size(), 3u);
  const omnindt::Expected<std::vector<Column>> flattened = r.flatten("all_types");
  ASSERT_TRUE(flattened.ok()) << flattened.error();
  const std::vector<Column> &cols = flattened.value();
  std::vector<std::string> names;
  for (const Column &c : cols) names.push_back(c.name);
  const std::vector<std::string> expected = {"timestamp", "i8",       "u8",       "i16",      "u16",     "i32",
                                             "u32",       "i64",      "f",        "d",        "b",       "c",
                                             "ai16[0]",   "ai16[1]",  "ai16[2]",  "ad[0]",    "ad[1]",   "text[0]",
                                             "text[1]",   "text[2]",  "text[3]",  "text[4]",  "ab[0]",   "ab[1]"};
  EXPECT_EQ(names, expected);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(sub->samples[static_cast<size_t>(k)], samples[static_cast<size_t>(k)]) << "bytes differ in sample " << k;
    const uint8_t *p = sub->samples[static_cast<size_t>(k)].data();
    auto col = [&](const char *n) {
      for (const Column &c : cols)
        if (c.name == n) return Reader::value_as_double(c.type, p + c.offset);
      ADD_FAILURE() << n;
      return 0.0;
    };
    auto text = [&](const char *n) {
      for (const Column &c : cols)
        if (c.name == n) return Reader::format_value(c.type, p + c.offset);
      return std::string("missing");
    };
    EXPECT_EQ(col("i8"), -128 + k);
    EXPECT_EQ(col("u8"), 255 - k);
    EXPECT_EQ(col("i16"), -32768 + k);
    EXPECT_EQ(col("u16"), 65535 - k);
    EXPECT_EQ(col("i32"), static_cast<double>(INT32_MIN + k));
    EXPECT_EQ(col("u32"), static_cast<double>(UINT32_MAX - static_cast<uint32_t>(k)));
    EXPECT_EQ(text("i64"), std::to_string(INT64_MIN + k));
    EXPECT_EQ(text("timestamp"), std::to_string(1000 + k));
    EXPECT_EQ(static_cast<float>(col("f")), 3.1415927f * static_cast<float>(k + 1));
    EXPECT_EQ(col("d"), -2.718281828459045 * (k + 1));
    EXPECT_EQ(std::stod(text("d")), -2.718281828459045 * (k + 1)) << "text must round-trip doubles";
    EXPECT_EQ(std::stof(text("f")), 3.1415927f * static_cast<float>(k + 1)) << "text must round-trip floats";
    EXPECT_EQ(col("b"), k % 2);
    EXPECT_EQ(col("c"), 'a' + k);
    EXPECT_EQ(col("ai16[2]"), 2000 - k);
    EXPECT_EQ(col("ad[0]"), 1e-300);
    EXPECT_EQ(col("text[0]"), 'o');
    EXPECT_EQ(col("ab[0]"), 1);
    EXPECT_EQ(col("ab[1]"), 0);
  }
}

// Nested formats: each defined once, nested before use; flattened names like pyulog's.
TEST(ULogRoundTrip, NestedFormatsDefinedOnceAndFlattened) {
  const std::map<std::string, std::string> defs = {
      {"outer", "uint64_t timestamp;inner[2] items;inner single;float f;"},
      {"other", "uint64_t timestamp;inner one;"},
      {"inner", "float a;uint8_t[3] b;deep d;"},
      {"deep", "int16_t z;"}};
  const FieldResolver resolve = [&](const std::string &n) -> const char * {
    auto it = defs.find(n);
    return it == defs.end() ? nullptr : it->second.c_str();
  };
  std::set<std::string> seen;
  std::vector<FormatDefinition> out;
  const omnindt::Status outer = collect_formats("outer", resolve, seen, out);
  ASSERT_TRUE(outer.ok()) << outer.error();
  const omnindt::Status other = collect_formats("other", resolve, seen, out);
  ASSERT_TRUE(other.ok()) << other.error();
  std::vector<std::string> order;
  for (const auto &d : out) order.push_back(d.name);
  EXPECT_EQ(order, (std::vector<std::string>{"deep", "inner", "outer", "other"}));
  EXPECT_FALSE(collect_formats("missing", resolve, seen, out).ok());
  const std::map<std::string, std::string> cyclic = {{"a", "b x;"}, {"b", "a y;"}};
  std::set<std::string> seen2;
  EXPECT_FALSE(collect_formats("a", [&](const std::string &n) { return cyclic.count(n) ? cyclic.at(n).c_str() : nullptr; }, seen2, out).ok());

  // inner = 4 + 3 + 2 = 9 bytes; outer = 8 + 18 + 9 + 4 = 39.
  std::vector<uint8_t> s;
  put<uint64_t>(s, 77);
  for (int i = 0; i < 3; ++i) {
    put<float>(s, 0.5f + static_cast<float>(i));
    for (int j = 0; j < 3; ++j) put<uint8_t>(s, static_cast<uint8_t>(10 * i + j));
    put<int16_t>(s, static_cast<int16_t>(-100 - i));
  }
  put<float>(s, 9.f);
  const auto f = write_log([&](LogWriter &w) {
    w.write_flag_bits(0, 0);
    for (const auto &d : out) w.write_format(d.name, d.fields);
    w.write_add_logged(0, 3, "outer");
    w.write_data(3, s.data(), s.size());
  });
  Reader r;
  const omnindt::Status parsed = r.parse(f.data(), f.size());
  ASSERT_TRUE(parsed.ok()) << parsed.error();
  EXPECT_EQ(r.type_size("inner"), 9u);
  ASSERT_EQ(r.type_size("outer"), s.size());
  const omnindt::Expected<std::vector<Column>> flattened = r.flatten("outer");
  ASSERT_TRUE(flattened.ok()) << flattened.error();
  const std::vector<Column> &cols = flattened.value();
  std::map<std::string, double> v;
  for (const Column &c : cols) v[c.name] = Reader::value_as_double(c.type, r.subscription("outer")->samples[0].data() + c.offset);
  EXPECT_EQ(v.size(), 1u + 3 * 5 + 1);
  EXPECT_EQ(v["timestamp"], 77);
  EXPECT_EQ(v["items[0].a"], 0.5);
  EXPECT_EQ(v["items[1].b[2]"], 12);
  EXPECT_EQ(v["items[1].d.z"], -101);
  EXPECT_EQ(v["single.a"], 2.5);
  EXPECT_EQ(v["single.d.z"], -102);
  EXPECT_EQ(v["f"], 9);
}

// The generated field strings of every bus topic describe exactly its struct.
TEST(ULogFormat, EveryGeneratedTopicFormatMatchesItsStruct) {
  std::set<std::string> seen;
  std::vector<FormatDefinition> defs;
  for (size_t i = 0; i < uORB::kTopicCount; ++i) {
    const orb_metadata *m = uORB::topics()[i];
    const omnindt::Status collected = collect_topic_formats(m, bus_field_resolver(), seen, defs);
    ASSERT_TRUE(collected.ok()) << collected.error();
  }
  const auto f = write_log([&](LogWriter &w) {
    w.write_flag_bits(0, 0);
    for (const auto &d : defs) w.write_format(d.name, d.fields);
  });
  Reader r;
  const omnindt::Status parsed = r.parse(f.data(), f.size());
  ASSERT_TRUE(parsed.ok()) << parsed.error();
  for (size_t i = 0; i < uORB::kTopicCount; ++i) {
    const orb_metadata *m = uORB::topics()[i];
    EXPECT_EQ(r.type_size(m->o_name), m->o_size) << m->o_name;
    const omnindt::Expected<std::vector<FormatField>> parsed_fields = Reader::parse_fields(m->o_fields);
    ASSERT_TRUE(parsed_fields.ok()) << parsed_fields.error();
    const std::vector<FormatField> &fields = parsed_fields.value();
    EXPECT_EQ(fields.front().type, "uint64_t") << m->o_name << ": ULog requires timestamp first";
    EXPECT_EQ(fields.front().name, "timestamp") << m->o_name;
  }
}

std::vector<uint8_t> sample_log(int samples) {
  return write_log([&](LogWriter &w) {
    w.write_flag_bits(0, 0);
    w.write_format("t", "uint64_t timestamp;uint32_t seq;");
    w.write_parameter_int32("X", 1);
    w.write_add_logged(0, 0, "t");
    for (uint32_t i = 0; i < static_cast<uint32_t>(samples); ++i) {
      std::vector<uint8_t> s;
      put<uint64_t>(s, 100u * i);
      put<uint32_t>(s, i);
      w.write_data(0, s.data(), s.size());
      if (i % 5 == 0) w.write_logging(LogLevel::Info, i, "text");
    }
  });
}

TEST(ULogReader, TruncatedFileReadsUpToLastCompleteMessage) {
  const auto full = sample_log(20);
  Reader whole;
  const omnindt::Status parsed = whole.parse(full.data(), full.size());
  ASSERT_TRUE(parsed.ok()) << parsed.error();
  ASSERT_EQ(whole.subscription("t")->samples.size(), 20u);
  // Boundaries of complete messages, to know what each cut must keep.
  std::vector<size_t> ends;
  for (size_t pos = 16; pos < full.size();) {
    pos += 3 + at<uint16_t>(full, pos);
    ends.push_back(pos);
  }
  for (size_t cut = 16; cut <= full.size(); ++cut) {
    Reader r;
    ASSERT_TRUE(r.parse(full.data(), cut).ok()) << cut;
    const size_t complete = static_cast<size_t>(std::upper_bound(ends.begin(), ends.end(), cut) - ends.begin());
    EXPECT_EQ(r.message_count(), complete) << cut;
    EXPECT_EQ(r.valid_bytes(), complete ? ends[complete - 1] : 16u) << cut;
    EXPECT_EQ(r.truncated(), r.valid_bytes() != cut) << cut;
    const LoggedSubscription *s = r.subscription("t");
    if (s) {
      for (size_t i = 0; i < s->samples.size(); ++i) EXPECT_EQ(at<uint32_t>(s->samples[i], 8), i);
    }
  }
  Reader r;
  EXPECT_FALSE(r.parse(full.data(), 15).ok());
  std::vector<uint8_t> bad = full;
  bad[0] = 'X';
  EXPECT_FALSE(r.parse(bad.data(), bad.size()).ok());
}

TEST(ULogReader, SkipsUnknownMessageTypesAndFlagsOddities) {
  auto f = sample_log(2);
  // Append an unknown message type 'Z' with 3 payload bytes, then a data message.
  const uint8_t z[] = {3, 0, 'Z', 1, 2, 3};
  f.insert(f.end(), z, z + sizeof(z));
  const uint8_t d[] = {14, 0, 'D', 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 9, 0, 0, 0};
  f.insert(f.end(), d, d + sizeof(d));
  Reader r;
  const omnindt::Status parsed = r.parse(f.data(), f.size());
  ASSERT_TRUE(parsed.ok()) << parsed.error();
  EXPECT_FALSE(r.truncated());
  EXPECT_EQ(r.subscription("t")->samples.size(), 3u);
  EXPECT_EQ(at<uint32_t>(r.subscription("t")->samples[2], 8), 9u);
}

// A sink far slower than the producer: the producer never waits, drops are counted, and each
// gap is marked by a dropout message before the data that follows it.
TEST(ULogWriter, SlowSinkDropsCountsAndMarksDropouts) {
  platform::clock_use_realtime();
  LogWriter::Options opt;
  opt.buffer_bytes = 8 * 1024;
  const auto delay = std::chrono::milliseconds(30);
  constexpr uint32_t kSamples = 3000;
  uint64_t worst_push_us = 0, dropped = 0, dropouts = 0;
  const auto f = write_log(
      [&](LogWriter &w) {
        w.write_flag_bits(0, 0);
        w.write_format("t", "uint64_t timestamp;uint32_t seq;uint8_t[100] blob;");
        w.write_add_logged(0, 0, "t");
        std::vector<uint8_t> s(112, 0);
        for (uint32_t i = 0; i < kSamples; ++i) {
          if (i == kSamples / 2) {
            // Let the backlog drain once mid-run, so that data follows a gap however the threads
            // are scheduled (on a loaded machine the whole loop can fit in the sink's first write).
            for (int k = 0; k < 2000 && w.stats().buffer_used > 0; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(1));
          }
          const uint64_t ts = hrt_absolute_time();
          std::memcpy(s.data(), &ts, 8);
          std::memcpy(s.data() + 8, &i, 4);
          const auto t0 = std::chrono::steady_clock::now();
          w.write_data(0, s.data(), s.size());
          const auto us = std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0).count();
          worst_push_us = std::max<uint64_t>(worst_push_us, static_cast<uint64_t>(us));
          if (i % 100 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        w.write_data(0, s.data(), s.size());  // after the backlog drained: closes the last gap
        const WriterStats st = w.stats();
        dropped = st.messages_dropped;
        dropouts = st.dropouts;
      },
      opt, delay);
  Reader r;
  const omnindt::Status parsed = r.parse(f.data(), f.size());
  ASSERT_TRUE(parsed.ok()) << parsed.error();
  const LoggedSubscription *sub = r.subscription("t");
  ASSERT_NE(sub, nullptr);
  EXPECT_GT(dropped, 0u) << "the slow sink must cause drops";
  EXPECT_GE(r.dropouts().size(), 1u);
  EXPECT_EQ(r.dropouts().size(), dropouts);
  EXPECT_EQ(sub->samples.size() + dropped, kSamples + 1) << "every sample is either written or counted as dropped";
  EXPECT_LT(worst_push_us, 5000u) << "the data path must never wait for the 30 ms sink";
  for (const Dropout &d : r.dropouts()) EXPECT_GE(d.duration_ms, 1);
  // Sequence numbers increase; a jump happens only where a dropout message sits.
  std::vector<uint8_t> kinds;  // walk messages to check that each gap is preceded by 'O'
  bool pending_gap_marker = false;
  uint32_t prev = UINT32_MAX;
  size_t gaps = 0;
  for (size_t pos = 16; pos + 3 <= f.size();) {
    const uint16_t len = at<uint16_t>(f, pos);
    const char type = static_cast<char>(f[pos + 2]);
    if (type == 'O') pending_gap_marker = true;
    if (type == 'D') {
      const uint32_t seq = at<uint32_t>(f, pos + 3 + 2 + 8);
      if (prev != UINT32_MAX && seq != prev + 1 && seq != kSamples - 1) {
        EXPECT_TRUE(pending_gap_marker) << "gap before seq " << seq << " without a dropout message";
        ++gaps;
      }
      pending_gap_marker = false;
      prev = seq;
    }
    pos += 3u + len;
  }
  EXPECT_GT(gaps, 0u);
  std::printf("slow sink: %u samples, %llu dropped, %zu dropouts (%llu ms), worst push %llu us\n", kSamples,
              static_cast<unsigned long long>(dropped), r.dropouts().size(),
              static_cast<unsigned long long>([&] { uint64_t t = 0; for (auto &d : r.dropouts()) t += d.duration_ms; return t; }()),
              static_cast<unsigned long long>(worst_push_us));
}

// Lockstep mode: a full ring waits (virtual time stands still) instead of dropping.
TEST(ULogWriter, LockstepModeWaitsInsteadOfDropping) {
  LogWriter::Options opt;
  opt.buffer_bytes = 2048;
  opt.wait_for_space_us = 2000000;
  constexpr uint32_t kSamples = 200;
  uint64_t dropped = 1;
  const auto f = write_log(
      [&](LogWriter &w) {
        w.write_flag_bits(0, 0);
        w.write_format("t", "uint64_t timestamp;uint32_t seq;uint8_t[100] blob;");
        w.write_add_logged(0, 0, "t");
        std::vector<uint8_t> s(112, 0);
        for (uint32_t i = 0; i < kSamples; ++i) {
          std::memcpy(s.data() + 8, &i, 4);
          EXPECT_TRUE(w.write_data(0, s.data(), s.size()));
        }
        dropped = w.stats().messages_dropped;
      },
      opt, std::chrono::milliseconds(2));
  Reader r;
  const omnindt::Status parsed = r.parse(f.data(), f.size());
  ASSERT_TRUE(parsed.ok()) << parsed.error();
  EXPECT_EQ(dropped, 0u);
  EXPECT_TRUE(r.dropouts().empty());
  ASSERT_EQ(r.subscription("t")->samples.size(), kSamples);
}

TEST(ULogWriter, BlockingDefinitionsWaitForSpaceAndRingRejectsOversize) {
  LogWriter::Options opt;
  opt.buffer_bytes = 256;
  const auto f = write_log(
      [](LogWriter &w) {
        w.write_flag_bits(0, 0);
        for (int i = 0; i < 50; ++i) w.write_parameter_int32("P" + std::to_string(i), i);  // 50 x ~16 B > 256 B
        std::vector<uint8_t> big(300);
        EXPECT_FALSE(w.write_data(0, big.data(), big.size()));
      },
      opt, std::chrono::microseconds(500));
  Reader r;
  const omnindt::Status parsed = r.parse(f.data(), f.size());
  ASSERT_TRUE(parsed.ok()) << parsed.error();
  EXPECT_EQ(r.parameters().size(), 50u) << "definitions are never dropped";
  EXPECT_EQ(r.parameter("P49")->as_double(), 49);
}

// A process killed (SIGKILL) while logging leaves a file that reads cleanly up to its last
// complete message, with samples in order. The kill comes 150 ms after the file holds a few dozen
// samples, not after fork(): a slow start (a loaded machine, a sanitizer build) was killed before
// it wrote the header.
TEST(ULogWriter, KilledProcessLeavesValidPrefix) {
  const std::string path = (std::filesystem::temp_directory_path() / ("ulog_kill_" + std::to_string(getpid()) + ".ulg")).string();
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    LogWriter::Options opt;
    opt.max_write_bytes = 200;  // small batches: many writes, so the kill lands between or inside them
    LogWriter w(opt);
    std::string error;
    if (!w.start_file(path, 1)) _exit(3);
    w.write_flag_bits(0, 0);
    w.write_format("t", "uint64_t timestamp;uint32_t seq;uint8_t[52] blob;");
    w.write_add_logged(0, 0, "t");
    std::vector<uint8_t> s(64, 0xAB);
    for (uint32_t i = 0;; ++i) {
      std::memcpy(s.data() + 8, &i, 4);
      while (!w.write_data(0, s.data(), s.size())) std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  std::error_code size_error;
  while (std::chrono::steady_clock::now() < deadline) {
    const auto bytes = std::filesystem::file_size(path, size_error);
    if (!size_error && bytes > 4096) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  Reader r;
  const omnindt::Status loaded = r.load_file(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error();
  std::filesystem::remove(path);
  const LoggedSubscription *sub = r.subscription("t");
  ASSERT_NE(sub, nullptr);
  EXPECT_GT(sub->samples.size(), 10u);
  for (size_t i = 0; i < sub->samples.size(); ++i) {
    ASSERT_EQ(sub->samples[i].size(), 64u);
    ASSERT_EQ(at<uint32_t>(sub->samples[i], 8), i);
  }
  EXPECT_TRUE(r.warnings().empty() || r.truncated());
}

// The disk refuses writes (here: the file size limit, RLIMIT_FSIZE, which cuts a write() in the
// middle like a full disk does) and later accepts them again. The part of a message that did go
// out is taken back, the lost data is marked by a dropout message, and writing resumes at a
// message boundary: the whole file stays readable.
TEST(ULogWriter, FullDiskLeavesAValidFileThatResumesAtAMessageBoundary) {
  const std::string path = (std::filesystem::temp_directory_path() / ("ulog_fsize_" + std::to_string(getpid()) + ".ulg")).string();
  constexpr uint32_t kSamples = 2000;
  constexpr size_t kBlob = 52;
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    signal(SIGXFSZ, SIG_IGN);  // a write beyond the limit then fails with EFBIG instead of killing
    rlimit lim{};
    getrlimit(RLIMIT_FSIZE, &lim);
    const rlim_t unlimited = lim.rlim_cur;
    lim.rlim_cur = 20011;
    if (setrlimit(RLIMIT_FSIZE, &lim) != 0) _exit(3);
    LogWriter::Options opt;
    opt.max_write_bytes = 333;  // batches that straddle the limit
    LogWriter w(opt);
    std::string error;
    if (!w.start_file(path, 1)) _exit(4);
    w.write_flag_bits(0, 0);
    w.write_format("t", "uint64_t timestamp;uint32_t seq;uint8_t[52] blob;");
    w.write_add_logged(0, 0, "t");
    std::vector<uint8_t> s(12 + kBlob);
    for (uint32_t i = 0; i < kSamples; ++i) {
      if (i == kSamples / 2) {
        // The file has hit the limit by now: wait for the writer to fail, then "free space".
        for (int k = 0; k < 2000 && w.stats().write_errors == 0; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        for (int k = 0; k < 2000 && w.stats().buffer_used > 0; ++k) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        lim.rlim_cur = unlimited;
        if (setrlimit(RLIMIT_FSIZE, &lim) != 0) _exit(5);
      }
      fill_sample(s, i);
      while (!w.write_data(0, s.data(), s.size())) std::this_thread::sleep_for(std::chrono::microseconds(50));
    }
    w.stop();
    _exit(w.stats().write_errors > 0 ? 0 : 6);
  }
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0) << "3-5: setup failed, 6: the size limit was never hit";
  Reader r;
  const omnindt::Status loaded = r.load_file(path);
  ASSERT_TRUE(loaded.ok()) << loaded.error();
  std::filesystem::remove(path);
  expect_intact(r, kBlob);
  const LoggedSubscription *sub = r.subscription("t");
  ASSERT_NE(sub, nullptr);
  ASSERT_GT(sub->samples.size(), 100u);
  EXPECT_LT(sub->samples.size(), kSamples) << "some samples were lost at the limit";
  uint32_t last = 0;
  std::memcpy(&last, sub->samples.back().data() + 8, 4);
  EXPECT_EQ(last, kSamples - 1) << "writing resumed after space came back";
  EXPECT_EQ(r.dropouts().size(), 1u) << "the lost stretch is marked by one dropout";
}

// A sink that can be made to fail (all or nothing, as the Sink contract requires) and to report
// little free space.
class FlakySink final : public Sink {
 public:
  std::atomic<bool> fail{false};
  std::atomic<int64_t> free{int64_t{1} << 40};
  bool write(const uint8_t *data, size_t size) override {
    if (fail) {
      errno_ = ENOSPC;
      return false;
    }
    std::lock_guard<std::mutex> lock(m_);
    bytes_.insert(bytes_.end(), data, data + size);
    return true;
  }
  bool sync() override { return true; }
  void close() override { closed = true; }
  int64_t free_bytes() override { return free; }
  int last_error() const override { return errno_; }
  std::vector<uint8_t> bytes() const {
    std::lock_guard<std::mutex> lock(m_);
    return bytes_;
  }
  std::atomic<bool> closed{false};

 private:
  mutable std::mutex m_;
  std::vector<uint8_t> bytes_;
  std::atomic<int> errno_{0};
};

bool wait_for(const std::function<bool()> &done) {
  for (int k = 0; k < 3000; ++k) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return done();
}

// Write errors are counted and reported (state, errno), the lost data becomes one dropout when
// writing works again, and free space under the floor stops the log cleanly: a last text message
// says why, the file is closed, and nothing after it reaches the disk.
TEST(ULogWriter, WriteErrorsAreCountedAndTheFreeSpaceFloorClosesTheFileCleanly) {
  platform::clock_use_realtime();
  LogWriter::Options opt;
  opt.min_free_bytes = 1 << 20;
  opt.free_check_interval_us = 1000;
  auto owned = std::make_unique<FlakySink>();
  FlakySink *sink = owned.get();
  LogWriter w(opt);
  ASSERT_TRUE(w.start(std::move(owned), 1));
  w.write_flag_bits(0, 0);
  w.write_format("t", "uint64_t timestamp;uint32_t seq;uint8_t[20] blob;");
  w.write_add_logged(0, 0, "t");
  std::vector<uint8_t> s(32);
  auto write_range = [&](uint32_t from, uint32_t to) {
    for (uint32_t i = from; i < to; ++i) {
      fill_sample(s, i);
      w.write_data(0, s.data(), s.size());
    }
    ASSERT_TRUE(wait_for([&] { return w.stats().buffer_used == 0; }));
  };
  write_range(0, 100);
  sink->fail = true;
  write_range(100, 200);
  WriterStats st = w.stats();
  EXPECT_GT(st.write_errors, 0u);
  EXPECT_EQ(st.state, WriterState::Failing);
  EXPECT_EQ(st.last_errno, ENOSPC);
  EXPECT_GE(st.messages_dropped, 100u) << "what the disk refused is counted as dropped";
  sink->fail = false;
  write_range(200, 300);
  st = w.stats();
  EXPECT_EQ(st.state, WriterState::Writing);
  EXPECT_EQ(st.dropouts, 1u);
  sink->free = 1000;  // below the 1 MiB floor
  ASSERT_TRUE(wait_for([&] { return w.stats().state == WriterState::StoppedNoSpace; }));
  EXPECT_TRUE(sink->closed) << "the file is closed as soon as the floor is reached";
  write_range(300, 400);
  EXPECT_EQ(w.stats().free_bytes, 1000);
  w.stop();

  const std::vector<uint8_t> f = sink->bytes();
  Reader r;
  const omnindt::Status parsed = r.parse(f.data(), f.size());
  ASSERT_TRUE(parsed.ok()) << parsed.error();
  expect_intact(r, 20);
  const LoggedSubscription *sub = r.subscription("t");
  ASSERT_NE(sub, nullptr);
  EXPECT_EQ(sub->samples.size(), 200u) << "0..99 and 200..299";
  ASSERT_EQ(r.dropouts().size(), 1u);
  ASSERT_FALSE(r.logged().empty());
  EXPECT_NE(r.logged().back().text.find("free"), std::string::npos) << r.logged().back().text;
  EXPECT_EQ(r.logged().back().level, static_cast<uint8_t>(LogLevel::Err));
}

// Below the floor a log does not start; a sink that fails before the data section (the
// definitions are lost, so nothing after them could be read) stops the file for good.
TEST(ULogWriter, RefusesToStartBelowTheFloorAndStopsWhenDefinitionsAreLost) {
  LogWriter::Options opt;
  opt.min_free_bytes = 1 << 20;
  {
    auto sink = std::make_unique<FlakySink>();
    sink->free = 4096;
    LogWriter w(opt);
    const omnindt::Status started = w.start(std::move(sink), 1);
    EXPECT_FALSE(started.ok());
    EXPECT_NE(started.error().find("free"), std::string::npos) << started.error();
    EXPECT_FALSE(w.running());
  }
  auto owned = std::make_unique<FlakySink>();
  FlakySink *sink = owned.get();
  sink->fail = true;
  LogWriter w(opt);
  ASSERT_TRUE(w.start(std::move(owned), 1));
  w.write_flag_bits(0, 0);
  w.write_format("t", "uint64_t timestamp;uint32_t seq;uint8_t[20] blob;");
  ASSERT_TRUE(wait_for([&] { return w.stats().state == WriterState::StoppedFailed; }));
  sink->fail = false;
  w.write_add_logged(0, 0, "t");
  std::vector<uint8_t> s(32);
  fill_sample(s, 1);
  w.write_data(0, s.data(), s.size());
  w.stop();
  EXPECT_TRUE(sink->bytes().empty()) << "nothing is written after the definitions were lost";
}

}  // namespace

TEST(LogMacros, BusMisuseReachesTheFlightLogAsAnError) {
  uORB::Subscription log_sub{ORB_ID(log_message)};
  log_set_echo(false);
  struct WrongSize {
    uint64_t words[9];
  };
  static_assert(sizeof(WrongSize) != sizeof(cpuload_s));
  uORB::Publication<WrongSize> wrong{ORB_ID(cpuload)};
  EXPECT_FALSE(wrong.publish(WrongSize{}));
  log_set_echo(true);
  log_message_s msg{};
  bool found = false;
  while (log_sub.update(&msg)) {
    if (std::strstr(msg.text, "cpuload") != nullptr && std::strstr(msg.text, "refused") != nullptr) {
      found = true;
      EXPECT_EQ(msg.severity, static_cast<uint8_t>(Severity::Err));
    }
  }
  EXPECT_TRUE(found) << "the size mismatch was not logged";
}

// A line longer than a log_message (a report path, a cycle's result) reaches the flight log whole,
// in consecutive messages; the continuations are marked; a line past kMaxLogLine is cut there.
TEST(LogMacros, ALongLineIsSplitIntoMarkedContinuationsNotCut) {
  uORB::Subscription log_sub{ORB_ID(log_message)};
  log_message_s msg{};
  while (log_sub.update(&msg)) {
  }  // what earlier tests logged
  log_set_echo(false);
  std::string line = "ndt p3 c1:";
  for (int i = 0; line.size() < 300; ++i) line += " word" + std::to_string(i);
  OMNI_WARN("%s", line.c_str());
  std::string joined;
  int messages = 0;
  while (log_sub.update(&msg)) {
    const std::string text(msg.text, strnlen(msg.text, sizeof(msg.text)));
    EXPECT_EQ(msg.severity, static_cast<uint8_t>(Severity::Warning));
    if (messages++ == 0) {
      joined = text;
    } else {
      ASSERT_EQ(text.rfind(kLogContinuation, 0), 0u) << text;
      joined += text.substr(sizeof(kLogContinuation) - 1);
    }
  }
  EXPECT_EQ(messages, 3);
  EXPECT_EQ(joined, line);
  OMNI_INFO("%s", std::string(2000, 'x').c_str());  // cut at kMaxLogLine, within four messages
  size_t total = 0;
  messages = 0;
  while (log_sub.update(&msg)) {
    ++messages;
    total += strnlen(msg.text, sizeof(msg.text)) - (messages > 1 ? sizeof(kLogContinuation) - 1 : 0);
  }
  log_set_echo(true);
  EXPECT_EQ(messages, 4);
  EXPECT_EQ(total, kMaxLogLine);
}
