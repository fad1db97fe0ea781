#include "LoggerCore.hpp"

#include <sys/utsname.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <set>
#include <sstream>

#include "parameters/param.hpp"
#include "platform/shell.hpp"
#include "platform/time.hpp"
#include "ulog/ulog_formats.hpp"
#include "uorb/topics/log_message.hpp"
#include "uorb/topics/parameter_update.hpp"
#include "uorb/topics/uorb_topics.hpp"

namespace logger {

using namespace time_literals;

// ---------------------------------------------------------------- Profile

Profile Profile::default_profile(size_t big_bytes, uint32_t big_interval_ms) {
  Profile p;
  for (size_t i = 0; i < uORB::kTopicCount; ++i) {
    const orb_metadata *m = uORB::topics()[i];
    if (std::strcmp(m->o_name, "log_message") == 0) continue;
    p.entries.push_back(ProfileEntry{m->o_name, m->o_size >= big_bytes ? big_interval_ms : 0});
  }
  return p;
}

omnindt::Expected<Profile> Profile::parse(const std::string &text) {
  using Result = omnindt::Expected<Profile>;
  Profile out;
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  bool everything_else = false;
  uint32_t everything_else_ms = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (const size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string topic, interval, extra;
    if (!(words >> topic)) continue;
    ProfileEntry e{topic, 0};
    if (words >> interval) {
      long long v = 0;
      if (!platform::parse_int(interval, v) || v < 0 || v > 3600000) {
        return Result::failure("line " + std::to_string(lineno) + ": bad interval '" + interval + "' (ms)");
      }
      e.interval_ms = static_cast<uint32_t>(v);
    }
    if (words >> extra) {
      return Result::failure("line " + std::to_string(lineno) + ": expected 'topic [interval_ms]'");
    }
    if (topic == "*") {
      everything_else = true;
      everything_else_ms = e.interval_ms;
      continue;
    }
    if (uORB::topic_by_name(topic.c_str()) == nullptr) {
      return Result::failure("line " + std::to_string(lineno) + ": unknown topic '" + topic + "'");
    }
    out.entries.push_back(e);
  }
  if (everything_else) {
    for (size_t i = 0; i < uORB::kTopicCount; ++i) {
      const char *name = uORB::topics()[i]->o_name;
      if (std::strcmp(name, "log_message") == 0) continue;
      const bool named = std::any_of(out.entries.begin(), out.entries.end(), [name](const ProfileEntry &x) { return x.topic == name; });
      if (!named) out.entries.push_back(ProfileEntry{name, everything_else_ms});
    }
  }
  return out;
}

std::string Profile::to_text() const {
  std::string s;
  for (const ProfileEntry &e : entries) s += e.topic + " " + std::to_string(e.interval_ms) + "\n";
  return s;
}

// ---------------------------------------------------------------- LoggerCore

LoggerCore::LoggerCore(Profile profile, ulog::LogWriter::Options options)
    : profile_(std::move(profile)), writer_(options) {}

LoggerCore::~LoggerCore() { stop(); }

size_t LoggerCore::announced_count() const {
  return static_cast<size_t>(std::count_if(subs_.begin(), subs_.end(), [](const Sub &s) { return s.announced; }));
}

omnindt::Status LoggerCore::start_file(const std::string &path, const SessionInfo &info) {
  auto sink = std::make_unique<ulog::FileSink>();
  if (omnindt::Status opened = sink->open(path); !opened) return opened;
  path_ = path;
  omnindt::Status started = start(std::move(sink), info);
  if (!started) std::remove(path.c_str());  // nothing was written to it
  return started;
}

omnindt::Status LoggerCore::start(std::unique_ptr<ulog::Sink> sink, const SessionInfo &info) {
  if (logging()) return omnindt::Status::failure("already logging");
  // Everything that allocates happens here, before the first sample.
  subs_.clear();
  announced_.clear();
  nodes_seen_ = ~0u;
  size_t max_size = 0;
  for (const ProfileEntry &e : profile_.entries) {
    const orb_metadata *m = uORB::topic_by_name(e.topic.c_str());
    if (m == nullptr) continue;
    max_size = std::max<size_t>(max_size, m->o_size);
    for (uint8_t i = 0; i < uORB::ORB_MULTI_MAX_INSTANCES; ++i) {
      // Made before the instance exists, a subscription binds when it appears and gets
      // everything from its first sample on: that is the periodic rescan, at no cost.
      subs_.push_back(Sub{m, i, e.interval_ms * 1000, std::make_unique<uORB::Subscription>(m, i)});
    }
  }
  sample_.assign(std::max<size_t>(max_size, 8), 0);
  log_message_sub_ = std::make_unique<uORB::Subscription>(ORB_ID(log_message));
  param_update_sub_ = std::make_unique<uORB::Subscription>(ORB_ID(parameter_update));
  param_snapshot_.assign(omnindt::kParamCount, 0.0);
  next_msg_id_ = 0;
  samples_logged_ = 0;
  started_at_ = hrt_absolute_time();
  last_sync_ = started_at_;
  if (omnindt::Status started = writer_.start(std::move(sink), started_at_); !started) return started;
  write_definitions(info);
  return omnindt::Status::success();
}

void LoggerCore::write_definitions(const SessionInfo &info) {
  writer_.write_flag_bits(ulog::kCompatFlag0DefaultParameters, 0);

  // Formats of every profile topic, nested types first, each once. All are defined up front so
  // that instances appearing later only need an 'A' message.
  std::set<std::string> seen;
  std::vector<ulog::FormatDefinition> defs;
  for (const Sub &s : subs_) {
    if (const omnindt::Status collected = ulog::collect_topic_formats(s.meta, ulog::bus_field_resolver(), seen, defs);
        !collected) {
      writer_.write_logging(ulog::LogLevel::Err, started_at_, "logger: " + collected.error());
    }
  }
  for (const auto &d : defs) writer_.write_format(d.name, d.fields);

  writer_.write_info_string("sys_name", "omnindt");
  writer_.write_info_string("ver_sw", info.ver_sw);
  writer_.write_info_string("ver_hw", info.ver_hw);
  utsname u{};
  if (uname(&u) == 0) {
    writer_.write_info_string("sys_os_name", u.sysname);
    writer_.write_info_string("sys_os_ver", u.release);
  }
  writer_.write_info_string("sys_toolchain", "GNU GCC");
  writer_.write_info_string("sys_toolchain_ver", __VERSION__);
  writer_.write_info_int32("sys_autostart", info.autostart);
  if (!info.airframe.empty()) writer_.write_info_string("airframe", info.airframe);
  if (!info.vehicle_name.empty()) writer_.write_info_string("vehicle_name", info.vehicle_name);
  // The profile as multi information, in chunks to show (and test) continuation.
  const std::string text = profile_.to_text();
  for (size_t off = 0; off < text.size() || off == 0; off += 200) {
    writer_.write_info_multi("logger_profile", text.substr(off, 200), off > 0);
    if (text.empty()) break;
  }

  omnindt::ParamStore &ps = omnindt::ParamStore::instance();
  for (size_t i = 0; i < omnindt::kParamCount; ++i) {
    const int idx = static_cast<int>(i);
    const omnindt::ParamInfo &pi = omnindt::param_info(i);
    const double value = ps.get(idx), sys_default = pi.default_value, cfg_default = ps.default_value(idx);
    param_snapshot_[i] = value;
    const uint8_t both = ulog::kDefaultSystem | ulog::kDefaultConfiguration;
    if (pi.type == omnindt::ParamType::Float) {
      writer_.write_parameter_float(pi.name, static_cast<float>(value));
      if (sys_default == cfg_default) {
        writer_.write_parameter_default_float(pi.name, static_cast<float>(sys_default), both);
      } else {
        writer_.write_parameter_default_float(pi.name, static_cast<float>(sys_default), ulog::kDefaultSystem);
        writer_.write_parameter_default_float(pi.name, static_cast<float>(cfg_default), ulog::kDefaultConfiguration);
      }
    } else {  // int32 and bool are both int32_t in ULog, as in PX4
      writer_.write_parameter_int32(pi.name, static_cast<int32_t>(value));
      if (sys_default == cfg_default) {
        writer_.write_parameter_default_int32(pi.name, static_cast<int32_t>(sys_default), both);
      } else {
        writer_.write_parameter_default_int32(pi.name, static_cast<int32_t>(sys_default), ulog::kDefaultSystem);
        writer_.write_parameter_default_int32(pi.name, static_cast<int32_t>(cfg_default), ulog::kDefaultConfiguration);
      }
    }
  }
  if (param_update_sub_->updated()) {
    parameter_update_s pu;
    param_update_sub_->update(&pu);  // the snapshot above already holds these values
  }
}

void LoggerCore::log_parameter_changes() {
  parameter_update_s u;
  bool any = false;
  while (param_update_sub_->update(&u)) any = true;
  if (!any) return;
  const omnindt::ParamStore &ps = omnindt::ParamStore::instance();
  for (size_t i = 0; i < omnindt::kParamCount; ++i) {
    const double v = ps.get(static_cast<int>(i));
    if (v == param_snapshot_[i]) continue;
    const omnindt::ParamInfo &pi = omnindt::param_info(i);
    const bool ok = pi.type == omnindt::ParamType::Float
                        ? writer_.write_parameter_float(pi.name, static_cast<float>(v), false)
                        : writer_.write_parameter_int32(pi.name, static_cast<int32_t>(v), false);
    if (ok) param_snapshot_[i] = v;  // a dropped change is retried at the next update
  }
}

void LoggerCore::write_samples(Sub &s, hrt_abstime now) {
  if (s.interval_us > 0) {
    if (s.last_logged != 0 && now - s.last_logged < s.interval_us) return;
    bool got = false;
    while (s.sub->update(static_cast<void *>(sample_.data()))) got = true;  // the latest sample
    if (!got) return;
    s.last_logged = now;
    if (writer_.write_data(s.msg_id, sample_.data(), s.meta->o_size_no_padding)) ++samples_logged_;
    return;
  }
  while (s.sub->update(static_cast<void *>(sample_.data()))) {
    if (writer_.write_data(s.msg_id, sample_.data(), s.meta->o_size_no_padding)) ++samples_logged_;
  }
}

void LoggerCore::update() {
  if (!logging()) return;
  const hrt_abstime now = hrt_absolute_time();
  // Instances not yet announced: a bound subscription is checked at every poll (its first
  // sample must not be missed); an unbound one (no such instance yet, most of the topic x
  // instance pairs) only when a topic instance was created since the last look.
  const uint32_t created = uORB::Manager::instance().nodes_created();
  const bool look_unbound = created != nodes_seen_;
  nodes_seen_ = created;
  if (announced_.size() < subs_.size()) {
    for (size_t i = 0; i < subs_.size(); ++i) {
      Sub &s = subs_[i];
      if (s.announced || (!s.sub->subscribed() && !look_unbound)) continue;
      if (!s.sub->updated()) continue;  // binds the instance as soon as it exists
      if (s.msg_id == kNoId) s.msg_id = next_msg_id_++;
      if (!writer_.write_add_logged(s.instance, s.msg_id, s.meta->o_name)) continue;  // retry next poll
      s.announced = true;
      announced_.push_back(i);
    }
  }
  for (size_t i : announced_) write_samples(subs_[i], now);
  log_message_s lm;
  while (log_message_sub_->update(&lm)) {
    const uint8_t sev = std::min<uint8_t>(lm.severity, 7);
    writer_.write_logging(static_cast<ulog::LogLevel>('0' + sev), lm.timestamp,
                          std::string_view(lm.text, strnlen(lm.text, sizeof(lm.text))));
  }
  log_parameter_changes();
  if (now - last_sync_ >= 1_s) {
    writer_.write_sync();
    last_sync_ = now;
  }
}

void LoggerCore::stop() {
  writer_.stop();
  subs_.clear();
  announced_.clear();
  log_message_sub_.reset();
  param_update_sub_.reset();
}

}  // namespace logger
