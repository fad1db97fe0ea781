#pragma once
// The inspection report: one JSON object per line (JSON Lines), appended durably.
//
// Durability argument. A record is serialised into one buffer that ends with its only '\n'
// (JSON escapes newlines inside strings) and handed to one write() on an O_APPEND descriptor,
// then fsync'ed before append() returns: once append() succeeds the record survives a kill or a
// power cut. A process killed during the write leaves at most a prefix of that buffer, i.e. a
// tail without '\n' (or, after a crash of the file system's delayed allocation, NUL bytes, which
// contain no '\n' either). open() therefore cuts the file back to just after its last '\n' before
// appending, so a restart appends after the last complete record and never glues a new record to
// a torn one. A short write (full disk) is rolled back with ftruncate() to the previous length.
// An advisory flock() around the repair and each append keeps two writers of the same file from
// cutting each other's record in flight. The report path must be a regular file, not a symlink.
// Limits: one fsync per record (a few ms on a real disk): call it at record rate, not in a loop.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "inspection/MeasurementRecord.hpp"

namespace omnindt::inspection {

class ReportWriter {
 public:
  ReportWriter() = default;
  ~ReportWriter();
  ReportWriter(const ReportWriter &) = delete;
  ReportWriter &operator=(const ReportWriter &) = delete;

  // Opens `path` for appending (creating it and its directories), after cutting a trailing
  // partial line. Refused with what went wrong (nothing is open then).
  Status open(const std::string &path);
  void close();
  bool isOpen() const { return fd_ >= 0; }
  const std::string &path() const { return path_; }

  // Appends one record (toJson) as one line and fsyncs it; refused with the reason.
  Status append(const MeasurementRecord &record);
  // Appends `line` plus '\n' (line must not contain '\n'); refused with the reason.
  Status appendLine(std::string_view line);

  uint64_t recordsWritten() const { return records_; }
  uint64_t tornBytesRemoved() const { return torn_bytes_; }  // cut by the last open()

 private:
  int fd_{-1};
  std::string path_;
  uint64_t records_{0};
  uint64_t torn_bytes_{0};
};

// What a report file holds: its complete records in order. A trailing partial line is not a
// record (it is what a kill leaves) and is only counted; a complete line that is not a valid
// record is an error naming its line number.
struct ReportContents {
  std::vector<MeasurementRecord> records;
  uint64_t partial_tail_bytes{0};
};
Expected<ReportContents> readReport(const std::string &path);

}  // namespace omnindt::inspection
