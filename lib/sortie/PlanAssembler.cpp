#include "sortie/PlanAssembler.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>

#include <zlib.h>

namespace omnindt::sortie {

const char *toString(UploadRefusal r) {
  switch (r) {
    case UploadRefusal::None: return "none";
    case UploadRefusal::BadChunk: return "bad_chunk";
    case UploadRefusal::Oversize: return "oversize";
    case UploadRefusal::Timeout: return "timeout";
    case UploadRefusal::Crc: return "crc";
    case UploadRefusal::Replaced: return "replaced";
  }
  return "?";
}

uint32_t planCrc32(std::string_view text) {
  uLong crc = crc32(0L, Z_NULL, 0);
  // zlib takes uInt lengths: feed the text in pieces that fit.
  constexpr size_t kStep = 1u << 30;
  for (size_t at = 0; at < text.size(); at += kStep) {
    const size_t n = std::min(kStep, text.size() - at);
    crc = crc32(crc, reinterpret_cast<const Bytef *>(text.data() + at), static_cast<uInt>(n));
  }
  return static_cast<uint32_t>(crc);
}

size_t PlanAssembler::firstMissing() const {
  const auto it = std::find(have_.begin(), have_.end(), false);
  return static_cast<size_t>(it - have_.begin());
}

UploadEvent PlanAssembler::refuse(UploadRefusal why, std::string message) {
  state_ = UploadState::Refused;
  text_.clear();
  text_.shrink_to_fit();
  remember(id_);
  return UploadEvent{id_, UploadState::Refused, why, std::move(message), {}};
}

void PlanAssembler::remember(uint32_t id) {
  if (std::find(ended_.begin(), ended_.end(), id) != ended_.end()) return;
  ended_[next_ended_] = id;
  next_ended_ = (next_ended_ + 1) % ended_.size();
}

bool PlanAssembler::ended(uint32_t id) const { return std::find(ended_.begin(), ended_.end(), id) != ended_.end(); }

// What is wrong with a piece on its own (the first of an upload sets what the others must match).
std::optional<std::string> PlanAssembler::headerError(const PlanChunk &c) const {
  const size_t size = limits_.chunk_size;
  if (c.total_size == 0) return std::string("total size 0");
  const size_t expected_count = (static_cast<size_t>(c.total_size) + size - 1) / size;
  if (c.count != expected_count) {
    return "chunk count " + std::to_string(c.count) + " for " + std::to_string(c.total_size) + " bytes (expected " +
           std::to_string(expected_count) + " of " + std::to_string(size) + " bytes)";
  }
  if (c.index >= c.count) return "chunk index " + std::to_string(c.index) + " of " + std::to_string(c.count);
  const size_t offset = static_cast<size_t>(c.index) * size;
  const size_t expected_length = std::min(size, static_cast<size_t>(c.total_size) - offset);
  if (c.data.size() != expected_length) {
    return "chunk " + std::to_string(c.index) + " carries " + std::to_string(c.data.size()) + " bytes (expected " +
           std::to_string(expected_length) + ")";
  }
  return std::nullopt;
}

std::vector<UploadEvent> PlanAssembler::add(const PlanChunk &c, uint64_t now_us) {
  std::vector<UploadEvent> events;
  if (c.upload_id == 0) {
    events.push_back(UploadEvent{0, UploadState::Refused, UploadRefusal::BadChunk, "upload id 0", {}});
    return events;
  }
  if (c.upload_id != id_ || state_ == UploadState::None) {
    if (ended(c.upload_id)) return events;  // a late piece of an upload that ended
    if (state_ == UploadState::Receiving) {
      events.push_back(refuse(UploadRefusal::Replaced, "replaced by upload " + std::to_string(c.upload_id) + " after " +
                                                           std::to_string(received_count_) + " of " +
                                                           std::to_string(count_) + " chunks"));
    }
    // A new upload: its first piece (whichever arrives first) sets the header.
    id_ = c.upload_id;
    state_ = UploadState::Receiving;
    count_ = 0;
    total_ = 0;
    crc_ = 0;
    have_.clear();
    received_count_ = 0;
    text_.clear();
    if (c.total_size > limits_.max_total_size) {
      events.push_back(refuse(UploadRefusal::Oversize, "plan of " + std::to_string(c.total_size) + " bytes (at most " +
                                                           std::to_string(limits_.max_total_size) + ")"));
      return events;
    }
    if (auto e = headerError(c)) {
      events.push_back(refuse(UploadRefusal::BadChunk, *e));
      return events;
    }
    count_ = c.count;
    total_ = c.total_size;
    crc_ = c.crc32;
    have_.assign(count_, false);
    text_.assign(total_, '\0');
  }
  if (state_ != UploadState::Receiving) return events;  // ended: a late piece
  if (c.count != count_ || c.total_size != total_ || c.crc32 != crc_) {
    events.push_back(refuse(UploadRefusal::BadChunk, "chunk " + std::to_string(c.index) +
                                                         " disagrees with the upload's count, size or CRC"));
    return events;
  }
  if (auto e = headerError(c)) {
    events.push_back(refuse(UploadRefusal::BadChunk, *e));
    return events;
  }
  last_chunk_us_ = now_us;
  const size_t offset = static_cast<size_t>(c.index) * limits_.chunk_size;
  if (have_[c.index]) {
    if (std::memcmp(text_.data() + offset, c.data.data(), c.data.size()) != 0) {
      events.push_back(refuse(UploadRefusal::BadChunk, "chunk " + std::to_string(c.index) + " sent twice with other bytes"));
    } else {
      ++duplicates_;
    }
    return events;
  }
  std::memcpy(text_.data() + offset, c.data.data(), c.data.size());
  have_[c.index] = true;
  ++received_count_;
  if (received_count_ < count_) {
    events.push_back(UploadEvent{id_, UploadState::Receiving, UploadRefusal::None, {}, {}});
    return events;
  }
  const uint32_t crc = planCrc32(text_);
  if (crc != crc_) {
    char line[96];
    std::snprintf(line, sizeof line, "CRC-32 of the text %08x, the upload says %08x", crc, crc_);
    events.push_back(refuse(UploadRefusal::Crc, line));
    return events;
  }
  state_ = UploadState::Complete;
  remember(id_);
  events.push_back(UploadEvent{id_, UploadState::Complete, UploadRefusal::None, {}, std::move(text_)});
  text_.clear();
  return events;
}

std::optional<UploadEvent> PlanAssembler::poll(uint64_t now_us) {
  if (state_ != UploadState::Receiving || now_us < last_chunk_us_ || now_us - last_chunk_us_ < limits_.timeout_us) {
    return std::nullopt;
  }
  char line[128];
  std::snprintf(line, sizeof line, "%zu of %u chunks missing (first %zu) after %.1f s without one",
                static_cast<size_t>(count_) - received_count_, static_cast<unsigned>(count_), firstMissing(),
                static_cast<double>(limits_.timeout_us) * 1e-6);
  return refuse(UploadRefusal::Timeout, line);
}

}  // namespace omnindt::sortie
