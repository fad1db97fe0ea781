#include "uorb/uorb_commands.hpp"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <ostream>
#include <vector>

#include "uorb/Subscription.hpp"
#include "uorb/message_format.hpp"
#include "uorb/topics/uorb_topics.hpp"

namespace uORB {
namespace {

constexpr const char *kListenerUsage =
    "listener <topic> [-i <instance>] [-n <count>] [-t <timeout s>]\n"
    "  prints the latest sample, then waits for count-1 more (default timeout 2 s)";

int listener(platform::Shell &sh, const platform::Args &args) {
  if (args.size() < 2) {
    return sh.usage("listener", kListenerUsage);
  }
  long long instance = 0, count = 1;
  double timeout_s = 2.0;
  for (size_t i = 2; i < args.size(); i += 2) {
    if (i + 1 >= args.size()) {
      return sh.usage("listener", kListenerUsage);
    }
    bool ok = false;
    if (args[i] == "-i") {
      ok = platform::parse_int(args[i + 1], instance) && instance >= 0 && instance < ORB_MULTI_MAX_INSTANCES;
    } else if (args[i] == "-n") {
      ok = platform::parse_int(args[i + 1], count) && count >= 1 && count <= 100000;
    } else if (args[i] == "-t") {
      ok = platform::parse_double(args[i + 1], timeout_s) && timeout_s > 0 && timeout_s <= 3600;
    }
    if (!ok) {
      return sh.usage("listener", kListenerUsage);
    }
  }
  const orb_metadata *meta = topic_by_name(args[1].c_str());
  if (meta == nullptr) {
    sh.out() << "listener: no topic '" << args[1] << "' (see 'uorb top' for the topics of this image)\n";
    return 1;
  }
  Subscription sub(meta, static_cast<uint8_t>(instance));
  if (!sub.advertised()) {
    sh.out() << "listener: " << meta->o_name << " instance " << instance << " was never published\n";
    return 1;
  }
  std::vector<uint64_t> buffer(meta->o_size / 8 + 1);
  long long printed = 0;
  auto print_one = [&] {
    uint64_t timestamp = 0;
    std::memcpy(&timestamp, buffer.data(), sizeof(timestamp));
    const hrt_abstime now = hrt_absolute_time();
    char head[160];
    std::snprintf(head, sizeof(head), "TOPIC: %s instance %lld #%lld (published %.3f s ago)\n",
                  meta->o_name, instance, printed + 1,
                  now > timestamp ? static_cast<double>(now - timestamp) * 1e-6 : 0.0);
    sh.out() << head;
    print_message(sh.out(), meta, buffer.data());
    ++printed;
  };
  if (sub.update(buffer.data())) {
    print_one();
  }
  while (printed < count) {
    const bool got = sh.wait_until([&] { return sub.update(buffer.data()); },
                                   static_cast<hrt_abstime>(timeout_s * 1e6), 1000);
    if (!got) {
      sh.out() << "listener: no new sample of " << meta->o_name << " within " << timeout_s << " s\n";
      return 1;
    }
    print_one();
  }
  if (sub.lost() > 0) {
    sh.out() << "listener: " << sub.lost() << " samples not shown (published faster than read)\n";
  }
  return 0;
}

constexpr const char *kUorbUsage =
    "uorb top [-1] [-n <refreshes>] | uorb status\n"
    "  topics, instances, subscribers, queue, messages, rate over the last refresh.\n"
    "  top refreshes every second until Enter is pressed; -1 prints once, -n a given number\n"
    "  of times (scripts: without a terminal nothing can stop it, so it prints once)";

// Rates are differences against the previous print of the same table.
class TopicTable {
 public:
  void print(std::ostream &out) {
    const hrt_abstime now = hrt_absolute_time();
    char line[200];
    std::snprintf(line, sizeof(line), "%-36s %4s %4s %4s %10s %9s\n", "TOPIC NAME", "INST", "#SUB", "#Q", "#MSG",
                  "RATE(Hz)");
    out << line;
    int shown = 0;
    for (size_t t = 0; t < kTopicCount; ++t) {
      const orb_metadata *meta = topics()[t];
      for (uint8_t i = 0; i < ORB_MULTI_MAX_INSTANCES; ++i) {
        const DeviceNode *node = Manager::instance().node(meta, i);
        if (node == nullptr || !node->advertised()) {
          continue;
        }
        const uint64_t generation = node->generation();
        Snapshot before{0, 0};
        if (auto it = previous_.find(node); it != previous_.end()) {
          before = it->second;
        }
        const double dt = static_cast<double>(now - before.time) * 1e-6;
        const double rate = dt > 0 ? static_cast<double>(generation - before.generation) / dt : 0.0;
        previous_[node] = {generation, now};
        std::snprintf(line, sizeof(line), "%-36s %4u %4d %4u %10llu %9.1f\n", meta->o_name, i,
                      node->subscriber_count(), node->queue_size(), static_cast<unsigned long long>(generation),
                      rate);
        out << line;
        ++shown;
      }
    }
    std::snprintf(line, sizeof(line), "%d topic instances advertised of %zu topics\n", shown, kTopicCount);
    out << line;
  }

 private:
  struct Snapshot {
    uint64_t generation;
    hrt_abstime time;
  };
  std::map<const DeviceNode *, Snapshot> previous_;
};

int uorb_command(platform::Shell &sh, const platform::Args &args) {
  if (args.size() < 2 || (args[1] != "top" && args[1] != "status")) {
    return sh.usage("uorb", kUorbUsage);
  }
  long long refreshes = 0;  // 0: until interrupted
  bool once = args[1] == "status";
  for (size_t i = 2; i < args.size(); ++i) {
    if (args[i] == "-1") {
      once = true;
    } else if (args[i] == "-n" && i + 1 < args.size() && platform::parse_int(args[i + 1], refreshes) &&
               refreshes >= 1 && refreshes <= 100000) {
      ++i;
    } else {
      return sh.usage("uorb", kUorbUsage);
    }
  }
  // One table for the whole image: `uorb top -1` twice shows the rate between the two calls.
  static TopicTable table;
  if (once || (refreshes == 0 && !sh.can_be_interrupted())) {
    table.print(sh.out());
    return 0;
  }
  constexpr hrt_abstime kRefreshPeriod = 1000000;
  for (long long shown = 0; refreshes == 0 || shown < refreshes; ++shown) {
    if (sh.can_be_interrupted()) {
      sh.out() << "\033[2J\033[H";  // clear the terminal and home the cursor, like PX4's top
    }
    table.print(sh.out());
    sh.out() << std::flush;
    if (refreshes != 0 && shown + 1 == refreshes) {
      break;
    }
    if (sh.wait_until([&sh] { return sh.interrupted(); }, kRefreshPeriod, 10000)) {
      break;
    }
  }
  return 0;
}

}  // namespace

void register_commands(platform::Shell &shell) {
  shell.add_command("listener", "print samples of a topic by field", listener);
  shell.add_command("uorb", "uorb top [-1] [-n N]: topics, instances, rates, subscribers (refreshing)", uorb_command);
}

}  // namespace uORB
