#include "ulog/ulog_writer.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>

#include "platform/time.hpp"

namespace ulog {

// ---------------------------------------------------------------- FileSink

FileSink::~FileSink() { close(); }

omnindt::Status FileSink::open(const std::string &path) {
  close();
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd_ < 0) return omnindt::Status::failure("cannot create " + path + ": " + std::strerror(errno));
  size_ = 0;
  broken_ = false;
  last_errno_ = 0;
  return omnindt::Status::success();
}

bool FileSink::write(const uint8_t *data, size_t size) {
  if (fd_ < 0 || broken_) return false;
  size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd_, data + done, size - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      last_errno_ = errno;
      // Take back the part that went out, so that the file ends on a batch (message) boundary
      // and a later batch does not follow half a message.
      if (done > 0 && (::ftruncate(fd_, static_cast<off_t>(size_)) != 0 ||
                       ::lseek(fd_, static_cast<off_t>(size_), SEEK_SET) != static_cast<off_t>(size_))) {
        broken_ = true;
      }
      return false;
    }
    done += static_cast<size_t>(n);
  }
  size_ += size;
  return true;
}

int64_t FileSink::free_bytes() {
  struct statvfs st{};
  if (fd_ < 0 || ::fstatvfs(fd_, &st) != 0) return -1;
  return static_cast<int64_t>(st.f_bavail) * static_cast<int64_t>(st.f_frsize);
}

bool FileSink::sync() { return fd_ >= 0 && ::fsync(fd_) == 0; }

void FileSink::close() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

// ---------------------------------------------------------------- MessageRing

MessageRing::MessageRing(size_t capacity) : capacity_(capacity), buf_(new uint8_t[capacity]) {}

void MessageRing::copy_in(uint64_t pos, const void *src, size_t n) {
  const size_t at = static_cast<size_t>(pos % capacity_);
  const size_t first = std::min(n, capacity_ - at);
  std::memcpy(buf_.get() + at, src, first);
  if (first < n) std::memcpy(buf_.get(), static_cast<const uint8_t *>(src) + first, n - first);
}

void MessageRing::copy_out(uint64_t pos, void *dst, size_t n) const {
  const size_t at = static_cast<size_t>(pos % capacity_);
  const size_t first = std::min(n, capacity_ - at);
  std::memcpy(dst, buf_.get() + at, first);
  if (first < n) std::memcpy(static_cast<uint8_t *>(dst) + first, buf_.get(), n - first);
}

bool MessageRing::try_push(uint8_t type, const Part *parts, size_t count) {
  size_t payload = 0;
  for (size_t i = 0; i < count; ++i) payload += parts[i].size;
  if (payload > kMaxPayload) return false;
  const size_t total = kMessageHeaderSize + payload;
  const uint64_t head = head_.load(std::memory_order_relaxed);
  // Touch the consumer's cache line only when the ring looks full from the cached view.
  if (capacity_ - static_cast<size_t>(head - cached_tail_) < total) {
    cached_tail_ = tail_.load(std::memory_order_acquire);
    if (capacity_ - static_cast<size_t>(head - cached_tail_) < total) return false;
  }
  const uint8_t hdr[3] = {static_cast<uint8_t>(payload & 0xFF), static_cast<uint8_t>(payload >> 8), type};
  uint64_t pos = head;
  copy_in(pos, hdr, sizeof(hdr));
  pos += sizeof(hdr);
  for (size_t i = 0; i < count; ++i) {
    copy_in(pos, parts[i].data, parts[i].size);
    pos += parts[i].size;
  }
  head_.store(pos, std::memory_order_release);  // publishes the whole message at once
  return true;
}

size_t MessageRing::peek(uint8_t *dst, size_t max) const {
  const uint64_t tail = tail_.load(std::memory_order_relaxed);
  const uint64_t head = head_.load(std::memory_order_acquire);
  size_t avail = static_cast<size_t>(head - tail);
  if (avail > max) {
    // Cut at a message boundary so that each write() holds whole messages only.
    size_t n = 0;
    while (true) {
      uint8_t hdr[3];
      copy_out(tail + n, hdr, 3);
      const size_t len = kMessageHeaderSize + (static_cast<size_t>(hdr[0]) | (static_cast<size_t>(hdr[1]) << 8));
      if (n + len > max) break;
      n += len;
    }
    avail = n == 0 ? std::min(avail, max) : n;  // a single message larger than max goes in pieces
  }
  copy_out(tail, dst, avail);
  return avail;
}

// ---------------------------------------------------------------- LogWriter

LogWriter::LogWriter() : LogWriter(Options{}) {}
LogWriter::LogWriter(Options options) : options_(options) {
  options_.max_write_bytes = std::max<size_t>(options_.max_write_bytes, 64);
}
LogWriter::~LogWriter() { stop(); }

bool LogWriter::set_options(const Options &options) {
  if (running()) return false;
  options_ = options;
  options_.max_write_bytes = std::max<size_t>(options_.max_write_bytes, 64);
  return true;
}

const char *to_string(WriterState state) {
  switch (state) {
    case WriterState::Idle: return "idle";
    case WriterState::Writing: return "writing";
    case WriterState::Failing: return "failing (dropping data until a write succeeds)";
    case WriterState::StoppedNoSpace: return "stopped: free space under the floor";
    case WriterState::StoppedFailed: return "stopped: the file cannot be continued";
  }
  return "?";
}

omnindt::Status LogWriter::start(std::unique_ptr<Sink> sink, uint64_t start_timestamp) {
  if (running() || !sink) return omnindt::Status::failure(running() ? "already running" : "no sink");
  const int64_t free_now = sink->free_bytes();
  if (options_.min_free_bytes > 0 && free_now >= 0 && static_cast<uint64_t>(free_now) < options_.min_free_bytes) {
    return omnindt::Status::failure(std::to_string(free_now / (1024 * 1024)) + " MiB free, under the floor of " +
                                    std::to_string(options_.min_free_bytes / (1024 * 1024)) + " MiB: not logging");
  }
  free_bytes_ = free_now;
  std::memcpy(file_header_, kMagic, sizeof(kMagic));
  file_header_[7] = kVersion;
  std::memcpy(file_header_ + 8, &start_timestamp, sizeof(start_timestamp));
  ring_ = std::make_unique<MessageRing>(options_.buffer_bytes);
  scratch_.reset(new uint8_t[kDropoutMessageSize + std::min(options_.max_write_bytes, options_.buffer_bytes)]);
  sink_ = std::move(sink);
  stop_requested_ = false;
  bytes_queued_ = messages_dropped_ = bytes_dropped_ = dropouts_ = dropout_ms_ = 0;
  bytes_written_ = write_errors_ = 0;
  last_errno_ = 0;
  max_used_ = 0;
  dropping_ = false;
  data_section_written_ = false;
  failing_since_us_ = 0;
  set_state(WriterState::Writing);
  thread_ = std::thread([this] { writer_loop(); });
  pthread_setname_np(thread_.native_handle(), "log_writer");  // visible in top -H / gdb
  return omnindt::Status::success();
}

omnindt::Status LogWriter::start_file(const std::string &path, uint64_t start_timestamp) {
  auto sink = std::make_unique<FileSink>();
  if (omnindt::Status opened = sink->open(path); !opened) return opened;
  omnindt::Status started = start(std::move(sink), start_timestamp);
  if (!started) ::unlink(path.c_str());  // nothing was written: leave no empty file behind
  return started;
}

void LogWriter::stop() {
  if (!running()) return;
  stop_requested_.store(true, std::memory_order_release);
  thread_.join();
  const WriterState state = state_.load(std::memory_order_relaxed);
  if (state != WriterState::StoppedNoSpace && state != WriterState::StoppedFailed) {
    if (state == WriterState::Failing) {
      // A gap that never closed still gets its dropout marker, if the disk takes it now.
      uint8_t marker[kDropoutMessageSize];
      uint16_t duration = 0;
      make_dropout_marker(marker, duration);
      if (sink_->write(marker, sizeof(marker))) count_dropout(duration);
    }
    sink_->sync();
    sink_->close();
  }
}

namespace {
// Whether a batch of whole messages holds the first message of the data section ('A').
bool has_add_logged(const uint8_t *data, size_t n) {
  for (size_t pos = 0; pos + kMessageHeaderSize <= n;) {
    if (data[pos + 2] == static_cast<uint8_t>(MsgType::AddLogged)) return true;
    pos += kMessageHeaderSize + (static_cast<size_t>(data[pos]) | (static_cast<size_t>(data[pos + 1]) << 8));
  }
  return false;
}
size_t count_messages(const uint8_t *data, size_t n) {
  size_t count = 0;
  for (size_t pos = 0; pos + kMessageHeaderSize <= n; ++count) {
    pos += kMessageHeaderSize + (static_cast<size_t>(data[pos]) | (static_cast<size_t>(data[pos + 1]) << 8));
  }
  return count;
}
}  // namespace

// The 'O' message closing the current gap, in out[0..kDropoutMessageSize).
void LogWriter::make_dropout_marker(uint8_t *out, uint16_t &duration) const {
  const uint64_t gap_ms = (hrt_absolute_time() - failing_since_us_) / 1000;
  duration = static_cast<uint16_t>(std::clamp<uint64_t>(gap_ms, 1, 0xFFFF));
  out[0] = sizeof(duration);
  out[1] = 0;
  out[2] = static_cast<uint8_t>(MsgType::Dropout);
  out[3] = static_cast<uint8_t>(duration & 0xFF);
  out[4] = static_cast<uint8_t>(duration >> 8);
}

void LogWriter::count_dropout(uint16_t duration) {
  dropouts_.fetch_add(1, std::memory_order_relaxed);
  dropout_ms_.fetch_add(duration, std::memory_order_relaxed);
}

void LogWriter::write_batch(uint8_t *data, size_t n) {
  const WriterState state = state_.load(std::memory_order_relaxed);
  if (state == WriterState::StoppedNoSpace || state == WriterState::StoppedFailed) {
    messages_dropped_.fetch_add(count_messages(data, n), std::memory_order_relaxed);
    bytes_dropped_.fetch_add(n, std::memory_order_relaxed);
    return;
  }
  // After a gap the dropout message goes out in the same write as the batch (the room for it is
  // reserved in front of the batch): both reach the file, or neither does.
  const uint8_t *out = data;
  size_t out_n = n;
  uint16_t duration = 0;
  if (state == WriterState::Failing) {
    out -= kDropoutMessageSize;
    out_n += kDropoutMessageSize;
    make_dropout_marker(data - kDropoutMessageSize, duration);
  }
  if (sink_->write(out, out_n)) {
    bytes_written_.fetch_add(out_n, std::memory_order_relaxed);
    if (!data_section_written_ && has_add_logged(data, n)) data_section_written_ = true;
    if (state == WriterState::Failing) {
      count_dropout(duration);
      set_state(WriterState::Writing);
    }
    return;
  }
  messages_dropped_.fetch_add(count_messages(data, n), std::memory_order_relaxed);
  bytes_dropped_.fetch_add(n, std::memory_order_relaxed);
  write_errors_.fetch_add(1, std::memory_order_relaxed);
  last_errno_.store(sink_->last_error(), std::memory_order_relaxed);
  if (!data_section_written_) {
    // Formats or subscriptions are lost: data written after them could not be decoded.
    set_state(WriterState::StoppedFailed);
    sink_->close();
    return;
  }
  if (state == WriterState::Writing) {
    failing_since_us_ = hrt_absolute_time();
    set_state(WriterState::Failing);
  }
  check_free_space();  // a full disk: stop at once rather than retry every batch
}

void LogWriter::check_free_space() {
  const int64_t free_now = sink_->free_bytes();
  free_bytes_.store(free_now, std::memory_order_relaxed);
  if (options_.min_free_bytes > 0 && free_now >= 0 && static_cast<uint64_t>(free_now) < options_.min_free_bytes) {
    stop_for_space(free_now);
  }
}

void LogWriter::stop_for_space(int64_t free_now) {
  // The floor leaves room for these last few bytes: the dropout of a pending gap, then why the
  // log ends, so that the file itself says it was cut on purpose.
  char text[128];
  const int len = std::snprintf(text, sizeof(text), "logger: %lld MiB free, under the floor of %llu MiB: log closed",
                                static_cast<long long>(free_now / (1024 * 1024)),
                                static_cast<unsigned long long>(options_.min_free_bytes / (1024 * 1024)));
  const size_t text_len = std::min<size_t>(static_cast<size_t>(std::max(len, 0)), sizeof(text) - 1);
  const uint64_t now = hrt_absolute_time();
  const uint16_t payload = static_cast<uint16_t>(1 + sizeof(now) + text_len);
  uint8_t msg[kDropoutMessageSize + kMessageHeaderSize + 1 + sizeof(now) + sizeof(text)];
  uint8_t *l = msg + kDropoutMessageSize;
  l[0] = static_cast<uint8_t>(payload & 0xFF);
  l[1] = static_cast<uint8_t>(payload >> 8);
  l[2] = static_cast<uint8_t>(MsgType::Logging);
  l[3] = static_cast<uint8_t>(LogLevel::Err);
  std::memcpy(l + 4, &now, sizeof(now));
  std::memcpy(l + 4 + sizeof(now), text, text_len);
  // A pending gap gets its dropout marker first.
  const bool gap = state_.load(std::memory_order_relaxed) == WriterState::Failing;
  uint16_t duration = 0;
  if (gap) make_dropout_marker(msg, duration);
  const uint8_t *out = gap ? msg : l;
  const size_t out_n = (gap ? kDropoutMessageSize : 0) + kMessageHeaderSize + payload;
  if (sink_->write(out, out_n)) {
    bytes_written_.fetch_add(out_n, std::memory_order_relaxed);
    if (gap) count_dropout(duration);
  }
  sink_->sync();
  sink_->close();
  set_state(WriterState::StoppedNoSpace);
}

void LogWriter::writer_loop() {
  using clock = std::chrono::steady_clock;
  auto last_sync = clock::now();
  auto last_free_check = clock::now();
  const size_t max = std::min(options_.max_write_bytes, options_.buffer_bytes);
  // The file header is not a message (no size/type framing), so it never enters the ring.
  bool dirty = true;
  if (sink_->write(file_header_, sizeof(file_header_))) {
    bytes_written_.fetch_add(sizeof(file_header_), std::memory_order_relaxed);
  } else {
    write_errors_.fetch_add(1, std::memory_order_relaxed);
    last_errno_.store(sink_->last_error(), std::memory_order_relaxed);
    set_state(WriterState::StoppedFailed);
    sink_->close();
  }
  while (true) {
    // Read the stop flag before looking at the ring, so nothing pushed before stop() is lost.
    const bool stopping = stop_requested_.load(std::memory_order_acquire);
    // Peak fill, seen by the consumer just before each drain (kept off the producer's path).
    const size_t used = ring_->used();
    if (used > max_used_.load(std::memory_order_relaxed)) max_used_.store(used, std::memory_order_relaxed);
    uint8_t *batch = scratch_.get() + kDropoutMessageSize;
    const size_t n = ring_->peek(batch, max);
    if (n > 0) {
      write_batch(batch, n);
      ring_->consume(n);
      dirty = true;
    } else if (stopping) {
      break;
    } else {
      std::this_thread::sleep_for(std::chrono::microseconds(options_.idle_sleep_us));
    }
    const WriterState state = state_.load(std::memory_order_relaxed);
    if (state == WriterState::StoppedNoSpace || state == WriterState::StoppedFailed) continue;
    const auto now = clock::now();
    if (options_.min_free_bytes > 0 && now - last_free_check >= std::chrono::microseconds(options_.free_check_interval_us)) {
      check_free_space();
      last_free_check = now;
    }
    if (dirty && now - last_sync >= std::chrono::microseconds(options_.fsync_interval_us)) {
      sink_->sync();
      last_sync = clock::now();
      dirty = false;
    }
  }
}

bool LogWriter::push_nonblocking(uint8_t type, const Part *parts, size_t count) {
  size_t size = kMessageHeaderSize;
  for (size_t i = 0; i < count; ++i) size += parts[i].size;
  // Once dropping, keep dropping until a quarter of the ring is free again: one dropout per
  // stall with its real duration, not one per message that happened to fit in a sliver.
  if (dropping_ && ring_->free_space() < std::min<size_t>(ring_->capacity() / 4, size + 4096)) {
    messages_dropped_.fetch_add(1, std::memory_order_relaxed);
    bytes_dropped_.fetch_add(size, std::memory_order_relaxed);
    return false;
  }
  if (dropping_) {
    // Close the gap first: the dropout message goes before anything logged after it.
    const uint64_t gap_ms = (hrt_absolute_time() - drop_start_us_) / 1000;
    const uint16_t duration = static_cast<uint16_t>(std::clamp<uint64_t>(gap_ms, 1, 0xFFFF));
    const Part p{&duration, sizeof(duration)};
    if (ring_->try_push(static_cast<uint8_t>(MsgType::Dropout), &p, 1)) {
      dropping_ = false;
      dropouts_.fetch_add(1, std::memory_order_relaxed);
      dropout_ms_.fetch_add(duration, std::memory_order_relaxed);
      bytes_queued_.fetch_add(kMessageHeaderSize + sizeof(duration), std::memory_order_relaxed);
    }
  }
  if (!dropping_ && ring_->try_push(type, parts, count)) {
    bytes_queued_.fetch_add(size, std::memory_order_relaxed);
    return true;
  }
  if (!dropping_) {
    dropping_ = true;
    drop_start_us_ = hrt_absolute_time();
  }
  messages_dropped_.fetch_add(1, std::memory_order_relaxed);
  bytes_dropped_.fetch_add(size, std::memory_order_relaxed);
  return false;
}

bool LogWriter::write_message(MsgType type, const Part *parts, size_t count, bool blocking) {
  if (!ring_) return false;
  if (!blocking) {
    if (options_.wait_for_space_us > 0 && !dropping_) {
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::microseconds(options_.wait_for_space_us);
      while (!ring_->try_push(static_cast<uint8_t>(type), parts, count)) {
        if (std::chrono::steady_clock::now() >= deadline || !running()) {
          return push_nonblocking(static_cast<uint8_t>(type), parts, count);
        }
        std::this_thread::sleep_for(std::chrono::microseconds(100));
      }
      size_t size = kMessageHeaderSize;
      for (size_t i = 0; i < count; ++i) size += parts[i].size;
      bytes_queued_.fetch_add(size, std::memory_order_relaxed);
      return true;
    }
    return push_nonblocking(static_cast<uint8_t>(type), parts, count);
  }
  size_t size = kMessageHeaderSize;
  for (size_t i = 0; i < count; ++i) size += parts[i].size;
  if (size > ring_->capacity() || size - kMessageHeaderSize > kMaxPayload || !running()) return false;
  while (!ring_->try_push(static_cast<uint8_t>(type), parts, count)) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  bytes_queued_.fetch_add(size, std::memory_order_relaxed);
  return true;
}

namespace {
inline Part str_part(std::string_view s) { return Part{s.data(), s.size()}; }
// "type name" key of an info/parameter message, in a caller-provided buffer (no allocation).
size_t make_key(char *dst, size_t cap, std::string_view type, std::string_view name, int array = -1) {
  int n = array >= 0 ? std::snprintf(dst, cap, "%.*s[%d] %.*s", static_cast<int>(type.size()), type.data(), array,
                                     static_cast<int>(name.size()), name.data())
                     : std::snprintf(dst, cap, "%.*s %.*s", static_cast<int>(type.size()), type.data(),
                                     static_cast<int>(name.size()), name.data());
  if (n < 0) return 0;
  return std::min<size_t>({static_cast<size_t>(n), cap - 1, 255});
}
}  // namespace

void LogWriter::write_flag_bits(uint8_t compat0, uint8_t incompat0) {
  uint8_t payload[kFlagBitsPayload] = {};
  payload[0] = compat0;
  payload[8] = incompat0;  // appended_offsets stay 0: nothing is appended
  const Part p{payload, sizeof(payload)};
  write_message(MsgType::FlagBits, &p, 1, true);
}

void LogWriter::write_format(std::string_view name, std::string_view fields) {
  const Part parts[] = {str_part(name), {":", 1}, str_part(fields)};
  write_message(MsgType::Format, parts, 3, true);
}

void LogWriter::write_info(std::string_view key, const void *value, size_t size, bool blocking) {
  const uint8_t key_len = static_cast<uint8_t>(std::min<size_t>(key.size(), 255));
  const Part parts[] = {{&key_len, 1}, {key.data(), key_len}, {value, size}};
  write_message(MsgType::Info, parts, 3, blocking);
}

void LogWriter::write_info_string(std::string_view name, std::string_view value) {
  char key[256];
  const size_t n = make_key(key, sizeof(key), "char", name, static_cast<int>(value.size()));
  write_info(std::string_view(key, n), value.data(), value.size());
}

void LogWriter::write_info_int32(std::string_view name, int32_t value) {
  char key[256];
  const size_t n = make_key(key, sizeof(key), "int32_t", name);
  write_info(std::string_view(key, n), &value, sizeof(value));
}

void LogWriter::write_info_multi(std::string_view name, std::string_view value, bool is_continued) {
  char key[256];
  const size_t n = make_key(key, sizeof(key), "char", name, static_cast<int>(value.size()));
  const uint8_t cont = is_continued ? 1 : 0;
  const uint8_t key_len = static_cast<uint8_t>(n);
  const Part parts[] = {{&cont, 1}, {&key_len, 1}, {key, n}, str_part(value)};
  write_message(MsgType::InfoMultiple, parts, 4, true);
}

bool LogWriter::write_parameter_int32(std::string_view name, int32_t value, bool blocking) {
  char key[256];
  const size_t n = make_key(key, sizeof(key), "int32_t", name);
  const uint8_t key_len = static_cast<uint8_t>(n);
  const Part parts[] = {{&key_len, 1}, {key, n}, {&value, sizeof(value)}};
  return write_message(MsgType::Parameter, parts, 3, blocking);
}

bool LogWriter::write_parameter_float(std::string_view name, float value, bool blocking) {
  char key[256];
  const size_t n = make_key(key, sizeof(key), "float", name);
  const uint8_t key_len = static_cast<uint8_t>(n);
  const Part parts[] = {{&key_len, 1}, {key, n}, {&value, sizeof(value)}};
  return write_message(MsgType::Parameter, parts, 3, blocking);
}

void LogWriter::write_parameter_default_int32(std::string_view name, int32_t value, uint8_t default_types) {
  char key[256];
  const size_t n = make_key(key, sizeof(key), "int32_t", name);
  const uint8_t key_len = static_cast<uint8_t>(n);
  const Part parts[] = {{&default_types, 1}, {&key_len, 1}, {key, n}, {&value, sizeof(value)}};
  write_message(MsgType::ParameterDefault, parts, 4, true);
}

void LogWriter::write_parameter_default_float(std::string_view name, float value, uint8_t default_types) {
  char key[256];
  const size_t n = make_key(key, sizeof(key), "float", name);
  const uint8_t key_len = static_cast<uint8_t>(n);
  const Part parts[] = {{&default_types, 1}, {&key_len, 1}, {key, n}, {&value, sizeof(value)}};
  write_message(MsgType::ParameterDefault, parts, 4, true);
}

bool LogWriter::write_add_logged(uint8_t multi_id, uint16_t msg_id, std::string_view message_name) {
  const Part parts[] = {{&multi_id, 1}, {&msg_id, sizeof(msg_id)}, str_part(message_name)};
  return write_message(MsgType::AddLogged, parts, 3, false);
}

bool LogWriter::write_data(uint16_t msg_id, const void *payload, size_t size) {
  const Part parts[] = {{&msg_id, sizeof(msg_id)}, {payload, size}};
  return write_message(MsgType::Data, parts, 2, false);
}

bool LogWriter::write_logging(LogLevel level, uint64_t timestamp, std::string_view text) {
  const uint8_t lvl = static_cast<uint8_t>(level);
  const Part parts[] = {{&lvl, 1}, {&timestamp, sizeof(timestamp)}, str_part(text)};
  return write_message(MsgType::Logging, parts, 3, false);
}

bool LogWriter::write_logging_tagged(LogLevel level, uint16_t tag, uint64_t timestamp, std::string_view text) {
  const uint8_t lvl = static_cast<uint8_t>(level);
  const Part parts[] = {{&lvl, 1}, {&tag, sizeof(tag)}, {&timestamp, sizeof(timestamp)}, str_part(text)};
  return write_message(MsgType::LoggingTagged, parts, 4, false);
}

bool LogWriter::write_sync() {
  const Part p{kSyncMagic, sizeof(kSyncMagic)};
  return write_message(MsgType::Sync, &p, 1, false);
}

WriterStats LogWriter::stats() const {
  WriterStats s;
  s.bytes_queued = bytes_queued_.load(std::memory_order_relaxed);
  s.bytes_written = bytes_written_.load(std::memory_order_relaxed);
  s.messages_dropped = messages_dropped_.load(std::memory_order_relaxed);
  s.bytes_dropped = bytes_dropped_.load(std::memory_order_relaxed);
  s.dropouts = dropouts_.load(std::memory_order_relaxed);
  s.dropout_ms_total = dropout_ms_.load(std::memory_order_relaxed);
  s.write_errors = write_errors_.load(std::memory_order_relaxed);
  s.last_errno = last_errno_.load(std::memory_order_relaxed);
  s.free_bytes = free_bytes_.load(std::memory_order_relaxed);
  s.state = state_.load(std::memory_order_relaxed);
  s.buffer_used = ring_ ? ring_->used() : 0;
  s.buffer_max_used = max_used_.load(std::memory_order_relaxed);
  s.buffer_capacity = ring_ ? ring_->capacity() : 0;
  return s;
}

}  // namespace ulog
