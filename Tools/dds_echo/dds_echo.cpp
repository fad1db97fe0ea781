// dds_echo: prints what a vehicle's bridge publishes on one topic, as a companion computer sees
// it (`ros2 topic echo` without ROS). The topic, its type and its QoS come from the bridge's
// topic table, so a topic added there can be checked from the companion side at once.
//
//   dds_echo [--domain N] [--ns NS] [--count N] [--timeout S] [--topics FILE] <topic>
//
// <topic>    the topic's name on the wire (vehicle_status for rt/fmu/out/vehicle_status)
// --count    samples to print before exiting (default 1); --timeout: seconds to wait (default 10)
// --topics   the topic table (default: $OMNINDT_ROMFS/dds/dds_topics.yaml, else the source tree's)
// Exit status: 0 when --count samples arrived, 1 on timeout, 2 on a usage or table error.
// Loopback-only, like every participant the project creates (lib/dds/DdsParticipant.hpp).
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>

#include "dds/TopicTable.hpp"
#include "dds/VehicleLink.hpp"
#include "platform/shell.hpp"
#include "uorb/message_format.hpp"

using namespace omnindt;

namespace {

constexpr const char *kUsage =
    "usage: dds_echo [--domain N] [--ns NS] [--count N] [--timeout S] [--topics FILE] <topic>\n";

std::string default_table() {
  const char *romfs = std::getenv("OMNINDT_ROMFS");
  return romfs != nullptr && *romfs != '\0' ? std::string(romfs) + "/dds/dds_topics.yaml" : std::string(OMNINDT_DDS_TOPICS);
}

}  // namespace

int main(int argc, char **argv) {
  dds::ParticipantConfig cfg;
  cfg.name = "dds_echo";
  std::string ns;
  std::string topic;
  std::string table_path = default_table();
  long count = 1;
  double timeout_s = 10;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : nullptr;
    bool ok = true;
    if (a == "--domain" && v) {
      const Expected<long long> d = platform::parse_int_in(v, 0, 232);  // DDS domain ids
      ok = d.ok();
      cfg.domain_id = ok ? static_cast<int>(d.value()) : 0;
      ++i;
    } else if (a == "--ns" && v) {
      ns = v;
      ++i;
    } else if (a == "--count" && v) {
      const Expected<long long> n = platform::parse_int_in(v, 1, 1000000);
      ok = n.ok();
      count = ok ? static_cast<long>(n.value()) : 0;
      ++i;
    } else if (a == "--timeout" && v) {
      const Expected<double> t = platform::parse_double_in(v, 1e-3, 86400);
      ok = t.ok();
      timeout_s = ok ? t.value() : 0;
      ++i;
    } else if (a == "--topics" && v) {
      table_path = v;
      ++i;
    } else if (a == "-h" || a == "--help") {
      std::cout << kUsage;
      return 0;
    } else if (!a.empty() && a[0] != '-' && topic.empty()) {
      topic = a;
    } else {
      ok = false;
    }
    if (!ok) {
      std::cerr << "dds_echo: bad argument '" << a << (v ? std::string(" ") + v : "") << "'\n" << kUsage;
      return 2;
    }
  }
  if (topic.empty()) {
    std::cerr << kUsage;
    return 2;
  }
  auto table = dds::load_topic_table(table_path);
  if (!table.ok()) {
    std::cerr << "dds_echo: " << table.error() << "\n";
    return 2;
  }
  const dds::TopicEntry *entry = nullptr;
  for (const dds::TopicEntry &e : table.value().publications) {
    if (e.wire_name == topic) entry = &e;
  }
  if (entry == nullptr) {
    std::cerr << "dds_echo: '" << topic << "' is not a vehicle publication in " << table_path << "\n";
    return 2;
  }
  auto normalized = dds::normalize_namespace(ns);
  if (!normalized.ok()) {
    std::cerr << "dds_echo: " << normalized.error() << "\n";
    return 2;
  }
  auto participant = dds::DdsParticipant::create(cfg);
  if (!participant.ok()) {
    std::cerr << "dds_echo: " << participant.error() << "\n";
    return 2;
  }

  std::mutex mutex;
  std::atomic<long> printed{0};
  const orb_metadata *meta = entry->meta;
  // Declared after what its callbacks use, so it is destroyed (readers first) before them.
  dds::VehicleLink link(*participant.value(), normalized.value());
  auto sub = link.subscribe(entry->wire_name, meta->o_message, entry->wire->ros_type, entry->qos,
                            [&](const void *sample) {
                              std::lock_guard<std::mutex> lock(mutex);
                              if (printed >= count) return;
                              std::ostringstream text;
                              uORB::print_message(text, meta, sample);
                              std::cout << link.out_topic(entry->wire_name).substr(2) << " (" << entry->wire->ros_type
                                        << ")\n"
                                        << text.str() << std::flush;
                              ++printed;
                            },
                            entry->mapping);
  if (!sub.ok()) {
    std::cerr << "dds_echo: " << sub.error() << "\n";
    return 2;
  }
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (printed < count && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (printed < count) {
    std::cerr << "dds_echo: " << printed << " of " << count << " samples of " << link.out_topic(entry->wire_name)
              << " in " << timeout_s << " s (" << (link.matched_subscriptions() > 0 ? "writer matched" : "no writer matched")
              << ")\n";
    return 1;
  }
  return 0;
}
