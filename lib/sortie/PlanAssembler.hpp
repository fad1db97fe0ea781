#pragma once
// Puts an inspection plan's text back together from the pieces a companion sends over DDS
// (msg/SortiePlanChunk.msg): pure, no bus, no clock (the caller passes the time). The text it
// completes goes to parsePlan() like a file the shell reads.
//
// One upload at a time, named by its upload id. Pieces may come in any order; a repeated piece
// with the same bytes is ignored, with other bytes it refuses the upload. Every piece must agree
// with the first on the count, the total size and the CRC, and carry exactly its share of the
// text (chunk_size bytes, the rest in the last one). A piece with a new upload id ends an
// unfinished upload (refused: replaced) and starts the new one. Late pieces of an upload that has
// ended (complete or refused) are ignored. No piece for `timeout_us` refuses an unfinished upload
// (poll()). When every piece is in, the CRC-32 (zlib's) of the whole text decides.
//
// Limits: one upload in flight (a second companion uploading at the same time replaces the
// first's, which is told so); memory is the upload's total size, at most max_total_size.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace omnindt::sortie {

struct PlanChunk {
  uint32_t upload_id{0};
  uint16_t index{0};
  uint16_t count{0};
  uint32_t total_size{0};
  uint32_t crc32{0};
  std::string_view data;  // the bytes this piece carries
};

struct PlanAssemblerLimits {
  size_t chunk_size{192};         // bytes per piece but the last (SortiePlanChunk DATA_SIZE)
  size_t max_total_size{65536};   // bytes (SortiePlanChunk MAX_TOTAL_SIZE)
  uint64_t timeout_us{10000000};  // no piece for this long: the upload is refused
};

// Values mirror msg/SortiePlanStatus.msg REFUSAL_* (ndt_mission static_asserts them).
enum class UploadRefusal : uint8_t { None = 0, BadChunk, Oversize, Timeout, Crc, Replaced };
const char *toString(UploadRefusal r);  // "bad_chunk", ...

enum class UploadState : uint8_t { None, Receiving, Complete, Refused };

// What a piece (or the passing of time) did to an upload.
struct UploadEvent {
  uint32_t upload_id{0};
  UploadState state{UploadState::None};  // Receiving (progress), Complete or Refused
  UploadRefusal refusal{UploadRefusal::None};
  std::string message;  // why it was refused
  std::string text;     // Complete: the whole text
};

// CRC-32 as zlib, Python's zlib.crc32 and the companion tool compute it.
uint32_t planCrc32(std::string_view text);

class PlanAssembler {
 public:
  explicit PlanAssembler(const PlanAssemblerLimits &limits = {}) : limits_(limits) {}
  void setTimeout(uint64_t timeout_us) { limits_.timeout_us = timeout_us; }

  // At most two events: the end of a replaced upload, then what the piece did to its own
  // (none for an ignored duplicate or a late piece of an upload that ended).
  std::vector<UploadEvent> add(const PlanChunk &chunk, uint64_t now_us);
  // The timeout of an unfinished upload.
  std::optional<UploadEvent> poll(uint64_t now_us);

  uint32_t uploadId() const { return id_; }  // the current (or last) upload, 0 before any
  UploadState state() const { return state_; }
  size_t chunksReceived() const { return received_count_; }
  size_t chunkCount() const { return have_.size(); }
  size_t firstMissing() const;  // chunkCount() when none is missing
  uint64_t duplicates() const { return duplicates_; }

 private:
  UploadEvent refuse(UploadRefusal why, std::string message);
  std::optional<std::string> headerError(const PlanChunk &c) const;
  void remember(uint32_t id);     // an upload that ended: its late pieces are ignored
  bool ended(uint32_t id) const;

  PlanAssemblerLimits limits_;
  uint32_t id_{0};
  UploadState state_{UploadState::None};
  uint16_t count_{0};
  uint32_t total_{0};
  uint32_t crc_{0};
  std::string text_;
  std::vector<bool> have_;
  size_t received_count_{0};
  uint64_t last_chunk_us_{0};
  uint64_t duplicates_{0};
  std::array<uint32_t, 8> ended_{};  // the last uploads that ended (0: none)
  size_t next_ended_{0};
};

}  // namespace omnindt::sortie
