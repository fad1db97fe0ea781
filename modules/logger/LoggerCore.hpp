#pragma once
// The logger's work, without the module shell: writes one ULog file from the bus. start()
// writes the definitions (formats of every profile topic with nested types, info, the whole
// parameter set with defaults); update() (one poll) announces instances as they appear, copies
// new samples into the writer's ring (never waits), turns log_message into 'L' messages and
// parameter changes into 'P', and adds a sync marker each second. Runs on one thread.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ulog/ulog_writer.hpp"
#include "uorb/Subscription.hpp"

namespace logger {

struct ProfileEntry {
  std::string topic;
  uint32_t interval_ms{0};  // 0: every sample
};

// Which topics at which rate. Text form: one "topic [interval_ms]" per line, '#' comments;
// a line "* [interval_ms]" logs every topic not named in the file at that interval (so a
// profile can thin a few topics and keep everything else, new topics included).
struct Profile {
  std::vector<ProfileEntry> entries;
  // Every topic of the image at full rate, except big ones (>= big_bytes) every big_interval_ms;
  // log_message is logged as text, not as data.
  static Profile default_profile(size_t big_bytes = 512, uint32_t big_interval_ms = 100);
  static omnindt::Expected<Profile> parse(const std::string &text);
  std::string to_text() const;
};

struct SessionInfo {
  std::string ver_sw{"unknown"};
  std::string ver_hw{"SITL"};
  std::string airframe;      // e.g. "4100_omnindt_octa"
  std::string vehicle_name;  // e.g. "omnindt_octa"
  int32_t autostart{0};
};

class LoggerCore {
 public:
  LoggerCore(Profile profile, ulog::LogWriter::Options options);
  ~LoggerCore();
  LoggerCore(const LoggerCore &) = delete;
  LoggerCore &operator=(const LoggerCore &) = delete;

  // Opens a log on `sink` (the file already created) and writes header and definitions. Fails
  // (with the reason) if the sink has less free space than the writer's floor.
  omnindt::Status start(std::unique_ptr<ulog::Sink> sink, const SessionInfo &info);
  // The same on a new file at `path`; a file that could not be started is removed again.
  omnindt::Status start_file(const std::string &path, const SessionInfo &info);
  // Writer options (buffer, free-space floor) for the next start; false while logging.
  bool set_writer_options(const ulog::LogWriter::Options &options) { return writer_.set_options(options); }
  const ulog::LogWriter::Options &writer_options() const { return writer_.options(); }
  // One poll of the bus. Never waits; allocates nothing.
  void update();
  // Drains and closes the file.
  void stop();
  bool logging() const { return writer_.running(); }

  ulog::WriterStats stats() const { return writer_.stats(); }
  size_t announced_count() const;
  const std::string &path() const { return path_; }
  uint64_t samples_logged() const { return samples_logged_; }
  uint64_t started_at() const { return started_at_; }

 private:
  static constexpr uint16_t kNoId = 0xFFFF;
  struct Sub {
    const orb_metadata *meta;
    uint8_t instance;
    uint32_t interval_us;
    std::unique_ptr<uORB::Subscription> sub;
    uint16_t msg_id{kNoId};
    bool announced{false};
    uint64_t last_logged{0};
  };
  void write_definitions(const SessionInfo &info);
  void log_parameter_changes();
  void write_samples(Sub &s, hrt_abstime now);
  std::vector<size_t> announced_;  // indices into subs_, in announcement order
  uint32_t nodes_seen_{~0u};       // uORB nodes_created() at the last look for new instances

  Profile profile_;
  ulog::LogWriter writer_;
  std::vector<Sub> subs_;
  std::vector<uint8_t> sample_;   // one message of the largest topic
  std::vector<double> param_snapshot_;
  std::unique_ptr<uORB::Subscription> log_message_sub_;
  std::unique_ptr<uORB::Subscription> param_update_sub_;
  uint16_t next_msg_id_{0};
  uint64_t last_sync_{0};
  uint64_t samples_logged_{0};
  uint64_t started_at_{0};
  std::string path_;
};

}  // namespace logger
