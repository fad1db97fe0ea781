#include "sortie/PlanAssembler.hpp"

#include <algorithm>
#include <fstream>
#include <random>
#include <sstream>

#include <gtest/gtest.h>

#include "sortie/InspectionPlan.hpp"

namespace omnindt::sortie {
namespace {

constexpr size_t kSize = 16;  // small pieces: many of them for a short text

PlanAssemblerLimits limits() {
  PlanAssemblerLimits l;
  l.chunk_size = kSize;
  l.max_total_size = 1000;
  l.timeout_us = 2000000;
  return l;
}

// The pieces a well-behaved companion sends for `text`.
std::vector<PlanChunk> split(const std::string &text, uint32_t id, size_t size = kSize) {
  std::vector<PlanChunk> chunks;
  const uint16_t count = static_cast<uint16_t>((text.size() + size - 1) / size);
  for (uint16_t i = 0; i < count; ++i) {
    PlanChunk c;
    c.upload_id = id;
    c.index = i;
    c.count = count;
    c.total_size = static_cast<uint32_t>(text.size());
    c.crc32 = planCrc32(text);
    c.data = std::string_view(text).substr(i * size, size);
    chunks.push_back(c);
  }
  return chunks;
}

const std::string kText = "name: a plan\npoints:\n  - {id: P-1}\n  - {id: P-2}\n";  // 49 bytes: 4 pieces

TEST(PlanCrc32, MatchesTheStandardCheckValue) {
  // The CRC-32 (IEEE 802.3) check value, as zlib and Python's zlib.crc32 give it.
  EXPECT_EQ(planCrc32("123456789"), 0xCBF43926u);
  EXPECT_EQ(planCrc32(""), 0u);
}

TEST(PlanAssembler, InOrderPiecesGiveTheTextOnce) {
  PlanAssembler a(limits());
  const auto chunks = split(kText, 7);
  ASSERT_EQ(chunks.size(), 4u);
  for (size_t i = 0; i + 1 < chunks.size(); ++i) {
    const auto ev = a.add(chunks[i], 1000 * i);
    ASSERT_EQ(ev.size(), 1u);
    EXPECT_EQ(ev[0].state, UploadState::Receiving);
    EXPECT_EQ(a.chunksReceived(), i + 1);
    EXPECT_EQ(a.firstMissing(), i + 1);
  }
  const auto done = a.add(chunks.back(), 5000);
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].state, UploadState::Complete);
  EXPECT_EQ(done[0].upload_id, 7u);
  EXPECT_EQ(done[0].text, kText);
  EXPECT_EQ(a.state(), UploadState::Complete);
  EXPECT_EQ(a.firstMissing(), 4u);
  // A late repeat of a piece after completion changes nothing.
  EXPECT_TRUE(a.add(chunks[1], 6000).empty());
  EXPECT_EQ(a.state(), UploadState::Complete);
}

TEST(PlanAssembler, AnyOrderWithDuplicatesGivesTheSameText) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    PlanAssembler a(limits());
    auto chunks = split(kText, 9);
    chunks.push_back(chunks[0]);
    chunks.push_back(chunks[2]);
    std::shuffle(chunks.begin(), chunks.end(), rng);
    std::string text;
    int completes = 0;
    for (const PlanChunk &c : chunks) {
      for (const UploadEvent &e : a.add(c, 0)) {
        EXPECT_NE(e.state, UploadState::Refused) << e.message;
        if (e.state == UploadState::Complete) {
          ++completes;
          text = e.text;
        }
      }
    }
    EXPECT_EQ(completes, 1);
    EXPECT_EQ(text, kText);
  }
}

TEST(PlanAssembler, MissingPieceTimesOutNamingIt) {
  PlanAssembler a(limits());
  const auto chunks = split(kText, 5);
  a.add(chunks[0], 0);
  a.add(chunks[1], 100000);
  a.add(chunks[3], 200000);
  EXPECT_EQ(a.firstMissing(), 2u);
  EXPECT_FALSE(a.poll(200000 + 1999999));  // just inside the timeout
  const auto ev = a.poll(200000 + 2000000);
  ASSERT_TRUE(ev);
  EXPECT_EQ(ev->state, UploadState::Refused);
  EXPECT_EQ(ev->refusal, UploadRefusal::Timeout);
  EXPECT_NE(ev->message.find("1 of 4 chunks missing (first 2)"), std::string::npos) << ev->message;
  // The missing piece, too late: ignored, the upload stays refused.
  EXPECT_TRUE(a.add(chunks[2], 3000000).empty());
  EXPECT_EQ(a.state(), UploadState::Refused);
  EXPECT_FALSE(a.poll(9000000));  // one refusal only
}

TEST(PlanAssembler, DuplicatesKeepTheUploadAlive) {
  PlanAssembler a(limits());
  const auto chunks = split(kText, 5);
  a.add(chunks[0], 0);
  a.add(chunks[0], 1500000);  // a resend: the companion is still there
  EXPECT_FALSE(a.poll(3000000));
  EXPECT_EQ(a.duplicates(), 1u);
}

TEST(PlanAssembler, NewUploadIdReplacesAStaleOne) {
  PlanAssembler a(limits());
  const auto old_chunks = split(kText, 1);
  a.add(old_chunks[0], 0);
  a.add(old_chunks[1], 0);
  const std::string other = "name: another plan\n";
  const auto chunks = split(other, 2);
  const auto ev = a.add(chunks[1], 10);
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[0].upload_id, 1u);
  EXPECT_EQ(ev[0].state, UploadState::Refused);
  EXPECT_EQ(ev[0].refusal, UploadRefusal::Replaced);
  EXPECT_NE(ev[0].message.find("replaced by upload 2 after 2 of 4 chunks"), std::string::npos) << ev[0].message;
  EXPECT_EQ(ev[1].upload_id, 2u);
  EXPECT_EQ(ev[1].state, UploadState::Receiving);
  // A late piece of the replaced upload does not come back and replace the new one.
  EXPECT_TRUE(a.add(old_chunks[2], 20).empty());
  const auto done = a.add(chunks[0], 30);
  ASSERT_EQ(done.size(), 1u);
  EXPECT_EQ(done[0].state, UploadState::Complete);
  EXPECT_EQ(done[0].text, other);
}

TEST(PlanAssembler, NewUploadAfterACompleteOneStartsCleanly) {
  PlanAssembler a(limits());
  for (const PlanChunk &c : split(kText, 1)) a.add(c, 0);
  ASSERT_EQ(a.state(), UploadState::Complete);
  const std::string v2 = kText + "# v2\n";  // (the pieces point into it)
  std::vector<UploadEvent> last;
  for (const PlanChunk &c : split(v2, 2)) last = a.add(c, 0);
  ASSERT_EQ(last.size(), 1u);  // no "replaced" for an upload that had ended
  EXPECT_EQ(last[0].state, UploadState::Complete);
  EXPECT_EQ(last[0].text, v2);
}

TEST(PlanAssembler, CrcMismatchRefusesTheText) {
  PlanAssembler a(limits());
  auto chunks = split(kText, 4);
  std::string corrupted = kText;
  corrupted[20] ^= 0x20;
  auto bad = split(corrupted, 4);
  for (auto &c : bad) c.crc32 = chunks[0].crc32;  // the CRC of the text the companion meant
  std::vector<UploadEvent> last;
  for (const PlanChunk &c : bad) last = a.add(c, 0);
  ASSERT_EQ(last.size(), 1u);
  EXPECT_EQ(last[0].refusal, UploadRefusal::Crc);
  EXPECT_TRUE(last[0].text.empty());
  EXPECT_NE(last[0].message.find("CRC-32"), std::string::npos);
}

TEST(PlanAssembler, OversizeIsRefusedAtTheFirstPiece) {
  PlanAssembler a(limits());
  const std::string big(1001, 'x');
  const auto ev = a.add(split(big, 3)[0], 0);
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0].refusal, UploadRefusal::Oversize);
  EXPECT_NE(ev[0].message.find("1001 bytes (at most 1000)"), std::string::npos) << ev[0].message;
  const std::string just(1000, 'x');
  std::vector<UploadEvent> last;
  for (const PlanChunk &c : split(just, 4)) last = a.add(c, 0);
  EXPECT_EQ(last.at(0).state, UploadState::Complete);
}

TEST(PlanAssembler, InconsistentPiecesAreRefused) {
  const auto good = split(kText, 6);
  auto expectRefused = [&](PlanChunk bad, const char *what, bool first) {
    PlanAssembler a(limits());
    if (!first) a.add(good[0], 0);
    const auto ev = a.add(bad, 0);
    ASSERT_EQ(ev.size(), 1u) << what;
    EXPECT_EQ(ev[0].refusal, UploadRefusal::BadChunk) << what;
    EXPECT_EQ(ev[0].state, UploadState::Refused) << what;
    EXPECT_FALSE(ev[0].message.empty());
  };
  PlanChunk c = good[1];
  c.count = 5;
  expectRefused(c, "count that does not fit the size", true);
  expectRefused(c, "count that disagrees", false);
  c = good[1];
  c.crc32 ^= 1;
  expectRefused(c, "CRC that disagrees", false);
  c = good[1];
  c.total_size = 50;
  expectRefused(c, "size that disagrees", false);
  c = good[3];
  c.data = c.data.substr(0, 0);
  expectRefused(c, "last piece too short", true);
  c = good[1];
  c.data = std::string_view(kText).substr(16, 15);
  expectRefused(c, "middle piece too short", false);
  c = good[1];
  c.index = 4;
  expectRefused(c, "index beyond the count", true);
  c = good[1];
  c.total_size = 0;
  c.count = 0;
  expectRefused(c, "empty text", true);
  c = good[1];
  const std::string other = "0123456789abcdef";
  c.data = other;
  {
    PlanAssembler a(limits());
    a.add(good[1], 0);
    const auto ev = a.add(c, 0);
    ASSERT_EQ(ev.size(), 1u);
    EXPECT_EQ(ev[0].refusal, UploadRefusal::BadChunk);
    EXPECT_NE(ev[0].message.find("sent twice with other bytes"), std::string::npos);
  }
  {
    PlanAssembler a(limits());
    c = good[0];
    c.upload_id = 0;
    const auto ev = a.add(c, 0);
    ASSERT_EQ(ev.size(), 1u);
    EXPECT_EQ(ev[0].refusal, UploadRefusal::BadChunk);
    EXPECT_EQ(a.state(), UploadState::None);  // nothing started
  }
}

// The bundled example plan, sent in the message's piece size, reads as the file does.
TEST(PlanAssembler, BundledExampleReadsAsTheFile) {
  std::ifstream in(std::string(OMNINDT_ROMFS) + "/sortie/two_walls.plan.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  ASSERT_GT(text.size(), 1000u);
  PlanAssembler a;  // the defaults: the message's 192-byte pieces
  auto chunks = split(text, 11, 192);
  std::reverse(chunks.begin(), chunks.end());
  std::string assembled;
  for (const PlanChunk &c : chunks) {
    for (const UploadEvent &e : a.add(c, 0)) {
      if (e.state == UploadState::Complete) assembled = e.text;
    }
  }
  ASSERT_EQ(assembled, text);
  const auto plan = parsePlan(assembled, "upload 11");
  ASSERT_TRUE(plan) << plan.error();
  EXPECT_EQ(plan.value().points.size(), 10u);
}

}  // namespace
}  // namespace omnindt::sortie
