#pragma once
// Buffered ULog writer: the producer (the logger's work item) encodes whole ULog messages into a
// preallocated single-producer/single-consumer byte ring; a writer thread drains the ring to a
// Sink (a file). The data path never allocates, never makes a syscall and never waits: when the
// ring is full the message is dropped and counted, and an 'O' dropout message with the gap's
// duration is written as soon as space returns. Only whole messages enter the ring and each
// batch leaves it with one write(), so a killed process leaves a file that is valid up to its
// last complete message (the reader tolerates a cut tail).
//
// The disk can refuse a batch (full, quota, file size limit): the sink takes back whatever part
// of it reached the file, so the file always ends on a message boundary. The writer counts the
// error, drops the batch and keeps trying; the first batch that goes through again is preceded
// by a dropout message covering the gap. Free space is checked when the log starts and every
// free_check_interval_us while writing: under min_free_bytes the writer appends a last text
// message saying so and closes the file (state StoppedNoSpace). A failure before the data
// section (the definitions are lost: nothing after them could be decoded) stops the file too
// (StoppedFailed). A stopped writer discards what it is given, so producers never stall.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "ulog/ulog_messages.hpp"
#include "util/Expected.hpp"

namespace ulog {

// Where the bytes go; runs on the writer thread only. write() writes everything or, on failure,
// leaves the destination as it was before the call (a partial write is undone).
class Sink {
 public:
  virtual ~Sink() = default;
  virtual bool write(const uint8_t *data, size_t size) = 0;
  virtual bool sync() = 0;
  virtual void close() = 0;
  // Bytes available to this sink on its file system; -1 if unknown (no floor applies).
  virtual int64_t free_bytes() { return -1; }
  // errno of the last failed write; 0 if none or unknown.
  virtual int last_error() const { return 0; }
};

// A regular file (created or truncated; a symlink at the path is refused). Retries short writes and EINTR; a write
// that fails part-way is cut back off the file (ftruncate to the last whole batch). If even that
// fails, the sink refuses every further write: the file then ends in a cut tail, which readers
// tolerate, never in a message followed by unrelated bytes.
class FileSink final : public Sink {
 public:
  ~FileSink() override;
  omnindt::Status open(const std::string &path);
  bool write(const uint8_t *data, size_t size) override;
  bool sync() override;
  void close() override;
  int64_t free_bytes() override;  // fstatvfs: blocks available to unprivileged users
  int last_error() const override { return last_errno_; }

 private:
  int fd_{-1};
  uint64_t size_{0};  // bytes of whole batches in the file
  bool broken_{false};
  int last_errno_{0};
};

// One piece of a message payload.
struct Part {
  const void *data;
  size_t size;
};

// Lock-free SPSC byte ring of whole messages. Producer: try_push. Consumer: peek/consume.
// Limits: capacity fixed at construction; one producer thread and one consumer thread.
class MessageRing {
 public:
  explicit MessageRing(size_t capacity);
  // Appends header(size, type) + parts as one message, or nothing if it does not fit.
  bool try_push(uint8_t type, const Part *parts, size_t count);
  size_t capacity() const { return capacity_; }
  // Producer: free bytes now (reads the consumer's position).
  size_t free_space() {
    cached_tail_ = tail_.load(std::memory_order_acquire);
    return capacity_ - static_cast<size_t>(head_.load(std::memory_order_relaxed) - cached_tail_);
  }
  size_t used() const { return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire); }
  // Consumer: copies up to max bytes of whole messages into dst; returns the byte count.
  size_t peek(uint8_t *dst, size_t max) const;
  void consume(size_t n) { tail_.store(tail_.load(std::memory_order_relaxed) + n, std::memory_order_release); }

 private:
  void copy_in(uint64_t pos, const void *src, size_t n);
  void copy_out(uint64_t pos, void *dst, size_t n) const;
  size_t capacity_;
  std::unique_ptr<uint8_t[]> buf_;
  alignas(64) std::atomic<uint64_t> head_{0};  // bytes ever pushed (producer)
  alignas(64) std::atomic<uint64_t> tail_{0};  // bytes ever consumed (consumer)
  alignas(64) uint64_t cached_tail_{0};  // producer's last view of tail_: reloaded only when it looks full
};

enum class WriterState : uint8_t {
  Idle,            // not started
  Writing,
  Failing,         // the last batch was refused by the sink; data is dropped until one succeeds
  StoppedNoSpace,  // free space fell under the floor: the file was closed with a last message
  StoppedFailed,   // the file cannot be continued (definitions lost or the sink broken)
};
const char *to_string(WriterState state);

struct WriterStats {
  uint64_t bytes_queued{0};     // accepted into the ring
  uint64_t bytes_written{0};    // handed to the sink successfully
  uint64_t messages_dropped{0};
  uint64_t bytes_dropped{0};
  uint64_t dropouts{0};         // 'O' messages written
  uint64_t dropout_ms_total{0};
  uint64_t write_errors{0};
  int last_errno{0};            // of the last failed write
  int64_t free_bytes{-1};       // at the last check; -1: unknown or never checked
  WriterState state{WriterState::Idle};
  size_t buffer_used{0};
  size_t buffer_max_used{0};
  size_t buffer_capacity{0};
};

class LogWriter {
 public:
  struct Options {
    size_t buffer_bytes{256 * 1024};
    size_t max_write_bytes{64 * 1024};  // one write() at most this big
    uint64_t fsync_interval_us{1000000};  // wall clock
    uint32_t idle_sleep_us{2000};         // writer thread poll when the ring is empty
    // 0 (real time): a full ring drops the message at once. > 0 (lockstep): wait up to this
    // many wall-clock us for space first. Virtual time stands still while the simulation waits,
    // so no deadline is missed and the log stays complete and deterministic; only a disk stalled
    // longer than this still produces a dropout.
    uint64_t wait_for_space_us{0};
    // Free space under which the log is closed (and does not start); 0: no floor.
    uint64_t min_free_bytes{0};
    uint64_t free_check_interval_us{1000000};  // wall clock
  };
  LogWriter();  // default Options
  explicit LogWriter(Options options);
  ~LogWriter();
  LogWriter(const LogWriter &) = delete;
  LogWriter &operator=(const LogWriter &) = delete;

  // Starts the writer thread on a sink (allocates the ring); the thread writes the 16-byte file
  // header (magic, version, start_timestamp) first. Refused if already running or if the sink
  // has less than min_free_bytes free.
  omnindt::Status start(std::unique_ptr<Sink> sink, uint64_t start_timestamp);
  // The same on a new file at `path`; a file that could not be started is removed again.
  omnindt::Status start_file(const std::string &path, uint64_t start_timestamp);
  // Drains everything, fsyncs, closes and joins the thread. Idempotent.
  void stop();
  bool running() const { return thread_.joinable(); }
  // Options for the next start(); refused (false) while running.
  bool set_options(const Options &options);
  const Options &options() const { return options_; }

  // --- Definitions section: may wait for ring space (the writer thread drains meanwhile);
  // call from the logging thread before data, never from a control loop.
  void write_flag_bits(uint8_t compat0, uint8_t incompat0);
  void write_format(std::string_view name, std::string_view fields);
  void write_info(std::string_view key, const void *value, size_t size, bool blocking = true);
  void write_info_string(std::string_view name, std::string_view value);  // "char[len] name"
  void write_info_int32(std::string_view name, int32_t value);
  void write_info_multi(std::string_view name, std::string_view value, bool is_continued);
  // Parameters: 'P' (also valid in the data section: blocking=false there).
  bool write_parameter_int32(std::string_view name, int32_t value, bool blocking = true);
  bool write_parameter_float(std::string_view name, float value, bool blocking = true);
  void write_parameter_default_int32(std::string_view name, int32_t value, uint8_t default_types);
  void write_parameter_default_float(std::string_view name, float value, uint8_t default_types);

  // --- Data section: never blocks; false if dropped.
  bool write_add_logged(uint8_t multi_id, uint16_t msg_id, std::string_view message_name);
  bool write_data(uint16_t msg_id, const void *payload, size_t size);
  bool write_logging(LogLevel level, uint64_t timestamp, std::string_view text);
  bool write_logging_tagged(LogLevel level, uint16_t tag, uint64_t timestamp, std::string_view text);
  bool write_sync();
  // Any message; blocking waits for space (definitions), otherwise dropout accounting applies.
  bool write_message(MsgType type, const Part *parts, size_t count, bool blocking);

  WriterStats stats() const;

 private:
  void writer_loop();
  // Writer thread: one batch of whole messages to the sink, with the failure handling above.
  // data has kDropoutMessageSize writable bytes in front of it (room for a dropout marker).
  void write_batch(uint8_t *data, size_t n);
  static constexpr size_t kDropoutMessageSize = kMessageHeaderSize + 2;
  void make_dropout_marker(uint8_t *out, uint16_t &duration) const;
  void count_dropout(uint16_t duration);
  void check_free_space();
  void stop_for_space(int64_t free_bytes);
  void set_state(WriterState s) { state_.store(s, std::memory_order_release); }
  bool push_nonblocking(uint8_t type, const Part *parts, size_t count);

  Options options_;
  std::unique_ptr<MessageRing> ring_;
  std::unique_ptr<Sink> sink_;
  std::unique_ptr<uint8_t[]> scratch_;  // the writer thread's linear copy for one write(), after a marker's room
  uint8_t file_header_[kFileHeaderSize]{};
  std::thread thread_;
  std::atomic<bool> stop_requested_{false};
  // Producer-side counters (single producer; atomics so that status can read them).
  std::atomic<uint64_t> bytes_queued_{0}, messages_dropped_{0}, bytes_dropped_{0}, dropouts_{0}, dropout_ms_{0};
  std::atomic<size_t> max_used_{0};
  uint64_t drop_start_us_{0};  // platform time of the first drop of the current gap, 0 = none
  bool dropping_{false};
  // Writer-thread counters and state.
  std::atomic<uint64_t> bytes_written_{0}, write_errors_{0};
  std::atomic<int> last_errno_{0};
  std::atomic<int64_t> free_bytes_{-1};
  std::atomic<WriterState> state_{WriterState::Idle};
  bool data_section_written_{false};  // a batch holding an 'A' message reached the sink
  uint64_t failing_since_us_{0};      // platform time of the first refused batch of a gap
};

}  // namespace ulog
