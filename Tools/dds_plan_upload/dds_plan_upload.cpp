// dds_plan_upload: sends an inspection plan (the YAML file `ndt_mission sortie` reads) to a vehicle
// over DDS, as a companion computer does, and waits for the vehicle's answer: the text in pieces
// on rt/[<ns>/]fmu/in/sortie_plan_chunk (msg/SortiePlanChunk.msg), the answer on
// rt/[<ns>/]fmu/out/sortie_plan_status. Pieces the vehicle reports missing are sent again.
// With --start, an accepted plan is then flown (vehicle_command DO_NDT, NDT_ACTION_SORTIE_START
// with the upload id) and the command's acknowledgement awaited.
//
//   dds_plan_upload [--domain N] [--ns NS] [--start] [--id N] [--rate HZ] [--timeout S] [--skip K] <plan.yaml>
//
// --id: the upload id (1..2^24; default random), --rate: pieces per second (default 50, at most the
// bridge's 100), --timeout: seconds for each wait (vehicle, decision; default 20), --skip: leave
// piece K out of the first pass (shows that a lost piece is recovered; the tests use it).
//
// Exit status: 0 accepted (and started with --start); 1 refused by the vehicle (its reason on
// stderr, with the plan's line for a plan that does not read); 2 usage or file error; 3 no
// answer (no vehicle, or none within --timeout). Loopback-only, like every participant the
// project creates (lib/dds/DdsParticipant.hpp).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <mutex>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include "dds/TopicTable.hpp"
#include "dds/VehicleLink.hpp"
#include "platform/shell.hpp"
#include "sortie/PlanAssembler.hpp"
#include "uorb/topics/sortie_plan_chunk.hpp"
#include "uorb/topics/sortie_plan_status.hpp"
#include "uorb/topics/vehicle_command_ack.hpp"

using namespace omnindt;
using Clock = std::chrono::steady_clock;

namespace {

constexpr const char *kUsage =
    "usage: dds_plan_upload [--domain N] [--ns NS] [--start] [--id N] [--rate HZ] [--timeout S] [--skip K] <plan.yaml>\n";
constexpr size_t kData = sortie_plan_chunk_s::DATA_SIZE;
constexpr uint16_t kComponent = 191;  // our vehicle_command source_component (MAV_COMP_ID_ONBOARD_COMPUTER)

const char *refusalName(uint8_t r) {
  switch (r) {
    case sortie_plan_status_s::REFUSAL_BAD_CHUNK: return "bad chunk";
    case sortie_plan_status_s::REFUSAL_OVERSIZE: return "oversize";
    case sortie_plan_status_s::REFUSAL_TIMEOUT: return "timeout";
    case sortie_plan_status_s::REFUSAL_CRC: return "crc";
    case sortie_plan_status_s::REFUSAL_REPLACED: return "replaced";
    case sortie_plan_status_s::REFUSAL_INVALID: return "invalid plan";
    case sortie_plan_status_s::REFUSAL_BUSY: return "busy";
    case sortie_plan_status_s::REFUSAL_NOT_ACCEPTED: return "not accepted";
    case sortie_plan_status_s::REFUSAL_START_FAILED: return "start failed";
    default: return "refused";
  }
}

template <size_t N>
std::string text(const char (&s)[N]) {
  return std::string(s, std::find(s, s + N, '\0'));
}

// The vehicle names the plan "upload <id>" in its messages; the user knows it by its file.
std::string withFileName(std::string error, uint32_t id, const std::string &path) {
  const std::string name = "upload " + std::to_string(id);
  if (error.rfind(name + ":", 0) == 0) error = path + error.substr(name.size());
  return error;
}

// What the vehicle said about our upload and our command (written on Fast DDS threads).
struct Answers {
  std::mutex mutex;
  std::optional<sortie_plan_status_s> status;  // the latest about our upload
  std::optional<vehicle_command_ack_s> ack;
};

const dds::TopicEntry *findEntry(const std::vector<dds::TopicEntry> &entries, const std::string &name) {
  for (const dds::TopicEntry &e : entries) {
    if (e.wire_name == name) return &e;
  }
  return nullptr;
}

}  // namespace

int main(int argc, char **argv) {
  dds::ParticipantConfig cfg;
  cfg.name = "dds_plan_upload";
  std::string ns, path;
  bool start = false;
  uint32_t id = 0;
  double rate_hz = 50, timeout_s = 20;
  long skip = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : nullptr;
    bool ok = true;
    if (a == "--domain" && v) {
      const Expected<long long> d = platform::parse_int_in(v, 0, 232);
      ok = d.ok();
      cfg.domain_id = ok ? static_cast<int>(d.value()) : 0;
      ++i;
    } else if (a == "--ns" && v) {
      ns = v;
      ++i;
    } else if (a == "--id" && v) {
      const Expected<long long> n = platform::parse_int_in(v, 1, 16777216);  // exact in DO_NDT's float param2
      ok = n.ok();
      id = ok ? static_cast<uint32_t>(n.value()) : 0;
      ++i;
    } else if (a == "--rate" && v) {
      const Expected<double> r = platform::parse_double_in(v, 1, 100);  // the bridge's limit: 100 Hz
      ok = r.ok();
      rate_hz = ok ? r.value() : 0;
      ++i;
    } else if (a == "--timeout" && v) {
      const Expected<double> t = platform::parse_double_in(v, 0.1, 3600);
      ok = t.ok();
      timeout_s = ok ? t.value() : 0;
      ++i;
    } else if (a == "--skip" && v) {
      const Expected<long long> k = platform::parse_int_in(v, 0, 65535);
      ok = k.ok();
      skip = ok ? static_cast<long>(k.value()) : -1;
      ++i;
    } else if (a == "--start") {
      start = true;
    } else if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (!a.empty() && a[0] != '-' && path.empty()) {
      path = a;
    } else {
      ok = false;
    }
    if (!ok) {
      std::cerr << "dds_plan_upload: bad argument '" << a << (v ? std::string(" ") + v : "") << "'\n" << kUsage;
      return 2;
    }
  }
  if (path.empty()) {
    std::cerr << kUsage;
    return 2;
  }
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string plan = ss.str();
  if (!in || plan.empty() || plan.size() > sortie_plan_chunk_s::MAX_TOTAL_SIZE) {
    std::cerr << "dds_plan_upload: " << path << ": "
              << (!in ? "cannot read it" : plan.empty() ? "empty" : "larger than the vehicle takes (65536 bytes)") << "\n";
    return 2;
  }
  if (id == 0) {
    std::random_device seed;
    id = std::uniform_int_distribution<uint32_t>(1, 16777216)(seed);
  }

  const char *romfs = std::getenv("OMNINDT_ROMFS");
  const std::string table_path =
      romfs != nullptr && *romfs != '\0' ? std::string(romfs) + "/dds/dds_topics.yaml" : std::string(OMNINDT_DDS_TOPICS);
  auto table = dds::load_topic_table(table_path);
  if (!table.ok()) {
    std::cerr << "dds_plan_upload: " << table.error() << "\n";
    return 2;
  }
  const dds::TopicEntry *chunk_entry = findEntry(table.value().subscriptions, "sortie_plan_chunk");
  const dds::TopicEntry *status_entry = findEntry(table.value().publications, "sortie_plan_status");
  const dds::TopicEntry *ack_entry = findEntry(table.value().publications, "vehicle_command_ack");
  const dds::TopicEntry *command_entry = findEntry(table.value().subscriptions, "vehicle_command");
  if (chunk_entry == nullptr || status_entry == nullptr || ack_entry == nullptr || command_entry == nullptr) {
    std::cerr << "dds_plan_upload: " << table_path
              << " lacks sortie_plan_chunk, sortie_plan_status, vehicle_command or vehicle_command_ack\n";
    return 2;
  }
  auto normalized = dds::normalize_namespace(ns);
  if (!normalized.ok()) {
    std::cerr << "dds_plan_upload: " << normalized.error() << "\n";
    return 2;
  }
  auto participant = dds::DdsParticipant::create(cfg);
  if (!participant.ok()) {
    std::cerr << "dds_plan_upload: " << participant.error() << "\n";
    return 2;
  }

  Answers answers;
  // Declared after what its callbacks use, so it is destroyed (readers first) before them.
  dds::VehicleLink link(*participant.value(), normalized.value());
  auto sub = link.subscribe(
      "sortie_plan_status", "sortie_plan_status", status_entry->wire->ros_type, status_entry->qos,
      [&](const void *s) {
        const auto &st = *static_cast<const sortie_plan_status_s *>(s);
        if (st.upload_id != id) return;  // an earlier upload's (transient local)
        std::lock_guard lock(answers.mutex);
        answers.status = st;
      },
      status_entry->mapping);
  auto ack_sub = sub.ok() ? link.subscribe(
                                "vehicle_command_ack", "vehicle_command_ack", ack_entry->wire->ros_type, ack_entry->qos,
                                [&](const void *s) {
                                  const auto &a = *static_cast<const vehicle_command_ack_s *>(s);
                                  if (a.command != vehicle_command_s::VEHICLE_CMD_DO_NDT || a.target_component != kComponent) return;
                                  std::lock_guard lock(answers.mutex);
                                  answers.ack = a;
                                },
                                ack_entry->mapping)
                          : sub;
  // Our own history deep enough for a burst of pieces that are not acknowledged yet.
  auto writer = link.publisher("sortie_plan_chunk", "sortie_plan_chunk", chunk_entry->wire->ros_type,
                               dds::QosSpec{true, false, 64});
  // Made now, so that it has matched the vehicle's reader when the start goes out (volatile).
  auto command_writer = link.publisher("vehicle_command", "vehicle_command", command_entry->wire->ros_type);
  if (!sub.ok() || !ack_sub.ok() || !writer.ok() || !command_writer.ok()) {
    std::cerr << "dds_plan_upload: "
              << (!sub.ok() ? sub.error() : !ack_sub.ok() ? ack_sub.error() : !writer.ok() ? writer.error() : command_writer.error())
              << "\n";
    return 2;
  }
  const Clock::time_point deadline =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  auto sleepMs = [](int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); };
  auto matched = [&] {
    return writer.value()->matched_readers() > 0 && command_writer.value()->matched_readers() > 0 &&
           link.matched_subscriptions() >= 2;
  };
  while (!matched() && Clock::now() < deadline) sleepMs(20);
  if (writer.value()->matched_readers() == 0) {
    std::cerr << "dds_plan_upload: no vehicle on " << link.in_topic("sortie_plan_chunk") << " within " << timeout_s
              << " s (is dds_bridge running, same domain and namespace?)\n";
    return 3;
  }

  const uint16_t count = static_cast<uint16_t>((plan.size() + kData - 1) / kData);
  const uint32_t crc = sortie::planCrc32(plan);
  std::printf("dds_plan_upload: %s: %zu bytes in %u chunks, CRC-32 %08x, upload %u to %s\n", path.c_str(), plan.size(),
              count, crc, id, link.in_topic("sortie_plan_chunk").c_str());
  std::fflush(stdout);
  auto sendFrom = [&](uint16_t first, long leave_out) {
    const auto period = std::chrono::duration<double>(1.0 / rate_hz);
    auto next = Clock::now();
    for (uint16_t i = first; i < count; ++i) {
      if (i == leave_out) continue;
      sortie_plan_chunk_s c{};
      c.timestamp = 0;  // unstamped: the bridge stamps it on arrival (no time sync needed)
      c.upload_id = id;
      c.chunk_index = i;
      c.chunk_count = count;
      c.total_size = static_cast<uint32_t>(plan.size());
      c.crc32 = crc;
      c.length = static_cast<uint16_t>(std::min(kData, plan.size() - i * kData));
      std::copy_n(plan.data() + i * kData, c.length, c.data);
      writer.value()->write(&c);
      next += std::chrono::duration_cast<Clock::duration>(period);
      std::this_thread::sleep_until(next);
    }
  };
  sendFrom(0, skip);
  // Until the vehicle has decided: pieces it still misses go again when it has been quiet a while.
  // (The vehicle repeats its status every second: progress is a change of the count, not a status.)
  auto last_progress = Clock::now();
  int received = -1;
  std::optional<sortie_plan_status_s> decided;
  while (!decided && Clock::now() < deadline) {
    sleepMs(20);
    std::optional<sortie_plan_status_s> st;
    {
      std::lock_guard lock(answers.mutex);
      st = answers.status;
    }
    if (st && st->state != sortie_plan_status_s::STATE_RECEIVING) {
      decided = st;
      break;
    }
    if (st && st->chunks_received != received) {
      received = st->chunks_received;
      last_progress = Clock::now();
    }
    if (Clock::now() - last_progress > std::chrono::milliseconds(1500)) {
      const uint16_t first = st ? std::min<uint16_t>(st->first_missing, count) : 0;
      std::printf("dds_plan_upload: vehicle has %u of %u chunks: sending again from %u\n",
                  st ? static_cast<unsigned>(st->chunks_received) : 0u, count, first);
      std::fflush(stdout);
      sendFrom(first, -1);
      last_progress = Clock::now();
    }
  }
  if (!decided) {
    std::cerr << "dds_plan_upload: no decision on upload " << id << " within " << timeout_s << " s\n";
    return 3;
  }
  if (decided->state == sortie_plan_status_s::STATE_REFUSED) {
    std::cerr << "dds_plan_upload: refused (" << refusalName(decided->refusal)
              << "): " << withFileName(text(decided->error), id, path) << "\n";
    return 1;
  }
  std::printf("dds_plan_upload: accepted: '%s', %u points (upload %u)\n", text(decided->name).c_str(),
              static_cast<unsigned>(decided->point_count), id);
  std::fflush(stdout);
  if (!start) return 0;

  // Fly it: DO_NDT SORTIE_START for this upload, acknowledged by ndt_mission (an acknowledgement
  // older than the acceptance is an earlier command's, kept by the transient-local topic).
  for (int attempt = 0; attempt < 3 && Clock::now() < deadline; ++attempt) {
    vehicle_command_s cmd{};
    cmd.command = vehicle_command_s::VEHICLE_CMD_DO_NDT;
    cmd.param1 = sortie_plan_status_s::NDT_ACTION_SORTIE_START;
    cmd.param2 = static_cast<float>(id);
    cmd.param3 = cmd.param4 = cmd.param7 = NAN;
    cmd.param5 = cmd.param6 = NAN;
    cmd.target_system = 0;  // the vehicle this namespace reaches
    cmd.source_component = kComponent;
    cmd.timestamp = 0;      // unstamped: the bridge stamps it on arrival
    cmd.from_external = true;
    command_writer.value()->write(&cmd);
    const Clock::time_point until = std::min<Clock::time_point>(deadline, Clock::now() + std::chrono::seconds(2));
    std::optional<vehicle_command_ack_s> ack;
    while (!ack && Clock::now() < until) {
      sleepMs(20);
      std::lock_guard lock(answers.mutex);
      if (answers.ack && answers.ack->timestamp >= decided->timestamp) ack = answers.ack;
    }
    if (!ack) continue;
    if (ack->result == vehicle_command_ack_s::VEHICLE_CMD_RESULT_ACCEPTED) {
      std::printf("dds_plan_upload: sortie started (progress on %s)\n", link.out_topic("ndt_mission_status").c_str());
      return 0;
    }
    sleepMs(300);  // the status that says why may follow the acknowledgement
    std::string why;
    {
      std::lock_guard lock(answers.mutex);
      if (answers.status && answers.status->refusal == ack->result_param2) why = text(answers.status->error);
    }
    std::cerr << "dds_plan_upload: start refused (" << refusalName(static_cast<uint8_t>(ack->result_param2)) << ")"
              << (why.empty() ? "" : ": ") << why << "\n";
    return 1;
  }
  std::cerr << "dds_plan_upload: no answer to the start command\n";
  return 3;
}
