#include "inspection/ReportWriter.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

namespace omnindt::inspection {

namespace {

Status errnoFailure(const std::string &what, const std::string &path) {
  return Status::failure(what + " " + path + ": " + std::strerror(errno));
}

// Holds an exclusive advisory lock for the scope.
class FileLock {
 public:
  explicit FileLock(int fd) : fd_(fd) {
    while (flock(fd_, LOCK_EX) != 0 && errno == EINTR) {
    }
  }
  ~FileLock() { flock(fd_, LOCK_UN); }
  FileLock(const FileLock &) = delete;
  FileLock &operator=(const FileLock &) = delete;

 private:
  int fd_;
};

// Length of the file up to and including its last '\n' (0 if it has none).
bool completeLength(int fd, off_t size, off_t &length) {
  char buf[4096];
  off_t end = size;
  while (end > 0) {
    const off_t begin = end > static_cast<off_t>(sizeof(buf)) ? end - static_cast<off_t>(sizeof(buf)) : 0;
    const size_t n = static_cast<size_t>(end - begin);
    size_t got = 0;
    while (got < n) {
      const ssize_t r = pread(fd, buf + got, n - got, begin + static_cast<off_t>(got));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) return false;
      got += static_cast<size_t>(r);
    }
    for (size_t i = n; i > 0; --i) {
      if (buf[i - 1] == '\n') {
        length = begin + static_cast<off_t>(i);
        return true;
      }
    }
    end = begin;
  }
  length = 0;
  return true;
}

}  // namespace

ReportWriter::~ReportWriter() { close(); }

void ReportWriter::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

Status ReportWriter::open(const std::string &path) {
  close();
  path_ = path;
  records_ = 0;
  torn_bytes_ = 0;
  const std::filesystem::path p(path);
  std::error_code ec;
  if (p.has_parent_path()) {
    std::filesystem::create_directories(p.parent_path(), ec);
    if (ec) return Status::failure("cannot create " + p.parent_path().string() + ": " + ec.message());
  }
  const bool existed = std::filesystem::exists(std::filesystem::symlink_status(p, ec));
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_APPEND | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (fd < 0) return errnoFailure("cannot open", path);
  struct stat st{};
  if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return Status::failure("cannot use " + path + ": not a regular file");
  }
  {
    FileLock lock(fd);
    if (fstat(fd, &st) != 0) {
      const Status e = errnoFailure("cannot stat", path);
      ::close(fd);
      return e;
    }
    off_t complete = 0;
    if (!completeLength(fd, st.st_size, complete)) {
      const Status e = errnoFailure("cannot read", path);
      ::close(fd);
      return e;
    }
    if (complete < st.st_size) {
      if (ftruncate(fd, complete) != 0 || fsync(fd) != 0) {
        const Status e = errnoFailure("cannot cut the torn tail of", path);
        ::close(fd);
        return e;
      }
      torn_bytes_ = static_cast<uint64_t>(st.st_size - complete);
    }
  }
  if (!existed) {
    // The new directory entry must survive a power cut too.
    const std::string dir = p.has_parent_path() ? p.parent_path().string() : std::string(".");
    const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dfd >= 0) {
      fsync(dfd);
      ::close(dfd);
    }
  }
  fd_ = fd;
  return Status::success();
}

Status ReportWriter::appendLine(std::string_view line) {
  if (fd_ < 0) return Status::failure("report not open");
  if (line.find('\n') != std::string_view::npos) return Status::failure("a record line must not contain a newline");
  std::string buffer;
  buffer.reserve(line.size() + 1);
  buffer.append(line);
  buffer.push_back('\n');
  FileLock lock(fd_);
  struct stat st{};
  if (fstat(fd_, &st) != 0) return errnoFailure("cannot stat", path_);
  size_t done = 0;
  while (done < buffer.size()) {
    const ssize_t n = ::write(fd_, buffer.data() + done, buffer.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const Status e = errnoFailure("cannot write", path_);
      // No partial record may stay behind: back to the length before this record.
      if (ftruncate(fd_, st.st_size) == 0) fsync(fd_);
      return e;
    }
    done += static_cast<size_t>(n);
  }
  if (fsync(fd_) != 0) return errnoFailure("cannot fsync", path_);
  ++records_;
  return Status::success();
}

Status ReportWriter::append(const MeasurementRecord &record) { return appendLine(toJson(record).dump()); }

Expected<ReportContents> readReport(const std::string &path) {
  using Result = Expected<ReportContents>;
  ReportContents out;
  std::ifstream in(path, std::ios::binary);
  if (!in) return Result::failure("cannot read " + path);
  std::stringstream text;
  text << in.rdbuf();
  const std::string all = text.str();
  size_t begin = 0;
  int line_no = 0;
  while (begin < all.size()) {
    const size_t end = all.find('\n', begin);
    if (end == std::string::npos) {
      out.partial_tail_bytes = all.size() - begin;
      break;
    }
    ++line_no;
    const std::string_view line(all.data() + begin, end - begin);
    begin = end + 1;
    if (line.empty()) continue;
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    const auto where = [&] { return path + ":" + std::to_string(line_no) + ": "; };
    if (j.is_discarded()) return Result::failure(where() + "not JSON");
    Expected<MeasurementRecord> record = fromJson(j);
    if (!record) return Result::failure(where() + record.error());
    out.records.push_back(std::move(record).value());
  }
  return out;
}

}  // namespace omnindt::inspection
