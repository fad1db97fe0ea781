#include "uorb/uorb_commands.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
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

using namespace time_literals;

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
  if (sub.update(static_cast<void *>(buffer.data()))) {
    print_one();
  }
  while (printed < count) {
    const bool got = sh.wait_until([&] { return sub.update(static_cast<void *>(buffer.data())); },
                                   static_cast<hrt_abstime>(timeout_s * 1e6), 1_ms);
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
    "  of times (scripts: without a terminal nothing can stop it, so it prints once)\n"
    "uorb publish <topic> [field=value ...] [-n count] [-r rate_hz]: publish a sample";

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

constexpr const char *kPublishUsage =
    "uorb publish <topic> [field=value ...] [-n count] [-r rate_hz]\n"
    "  publishes a sample (fields not given are 0, timestamp is now unless given); arrays as\n"
    "  v=1,2,3; bools true/false/1/0; -n repeats it count times at -r Hz (default 1 at once)";

// Writes one primitive element from text; false if the text does not fit the type.
bool write_value(const std::string &type, const std::string &text, uint8_t *dst) {
  if (type == "bool") {
    if (text != "true" && text != "false" && text != "1" && text != "0") return false;
    *dst = (text == "true" || text == "1") ? 1 : 0;
    return true;
  }
  double v = 0;
  if (text == "nan" || text == "NaN" || text == "NAN") {
    v = std::numeric_limits<double>::quiet_NaN();
  } else if (!platform::parse_double(text, v)) {
    return false;
  }
  auto put = [&](auto t, double lo, double hi) {
    using T = decltype(t);
    if (!(v >= lo && v <= hi) || v != std::floor(v)) return false;
    const T x = static_cast<T>(v);
    std::memcpy(dst, &x, sizeof x);
    return true;
  };
  if (type == "float") {
    if (std::isfinite(v) && std::fabs(v) > static_cast<double>(std::numeric_limits<float>::max())) return false;
    const float f = static_cast<float>(v);
    std::memcpy(dst, &f, sizeof f);
    return true;
  }
  if (type == "double") {
    std::memcpy(dst, &v, sizeof v);
    return true;
  }
  if (type == "int8_t") return put(int8_t{}, -128, 127);
  if (type == "uint8_t" || type == "char") return put(uint8_t{}, 0, 255);
  if (type == "int16_t") return put(int16_t{}, -32768, 32767);
  if (type == "uint16_t") return put(uint16_t{}, 0, 65535);
  if (type == "int32_t") return put(int32_t{}, -2147483648.0, 2147483647.0);
  if (type == "uint32_t") return put(uint32_t{}, 0, 4294967295.0);
  if (type == "int64_t") return put(int64_t{}, -9.2e18, 9.2e18);
  if (type == "uint64_t") return put(uint64_t{}, 0, 1.8e19);
  return false;
}

int publish_command(platform::Shell &sh, const platform::Args &args) {
  if (args.size() < 3) return sh.usage("uorb", kPublishUsage);
  const orb_metadata *meta = topic_by_name(args[2].c_str());
  if (meta == nullptr) {
    sh.out() << "uorb publish: no topic '" << args[2] << "'\n";
    return 1;
  }
  const omnindt::Expected<std::vector<FieldDescription>> parsed = parse_fields(meta->o_fields, nullptr);
  if (!parsed) {
    sh.out() << "uorb publish: " << meta->o_name << " has nested fields, which this command cannot set\n";
    return 1;
  }
  const std::vector<FieldDescription> &fields = parsed.value();
  std::vector<uint64_t> buffer(meta->o_size / 8 + 1, 0);
  auto *bytes = reinterpret_cast<uint8_t *>(buffer.data());
  long long count = 1;
  double rate = 0;
  bool stamped = false;
  for (size_t i = 3; i < args.size(); ++i) {
    const std::string &a = args[i];
    if (a == "-n" || a == "-r") {
      if (i + 1 >= args.size()) return sh.usage("uorb", kPublishUsage);
      const bool ok = a == "-n" ? platform::parse_int(args[++i], count) && count >= 1 && count <= 1000000
                                : platform::parse_double(args[++i], rate) && rate > 0 && rate <= 10000;
      if (!ok) return sh.usage("uorb", kPublishUsage);
      continue;
    }
    const size_t eq = a.find('=');
    const std::string name = a.substr(0, eq);
    const FieldDescription *f = nullptr;
    for (const auto &d : fields) {
      if (d.name == name && name.rfind("_padding", 0) != 0) f = &d;
    }
    if (eq == std::string::npos || f == nullptr) {
      sh.out() << "uorb publish: " << meta->o_name << " has no field '" << name << "'\n";
      return 1;
    }
    std::vector<std::string> values;
    std::string rest = a.substr(eq + 1);
    for (size_t at = 0;;) {
      const size_t comma = rest.find(',', at);
      values.push_back(rest.substr(at, comma == std::string::npos ? std::string::npos : comma - at));
      if (comma == std::string::npos) break;
      at = comma + 1;
    }
    const size_t n = static_cast<size_t>(f->array_size > 0 ? f->array_size : 1);
    if (values.size() > n) {
      sh.out() << "uorb publish: " << name << " takes " << n << " value(s)\n";
      return 1;
    }
    for (size_t k = 0; k < values.size(); ++k) {
      if (!write_value(f->type, values[k], bytes + f->offset + k * f->element_size)) {
        sh.out() << "uorb publish: '" << values[k] << "' is not a valid " << f->type << " for " << name << "\n";
        return 1;
      }
    }
    stamped = stamped || name == "timestamp";
  }
  DeviceNode *node = Manager::instance().get_or_create(meta, 0);
  if (node == nullptr) return 1;
  node->add_publisher();
  const hrt_abstime period = rate > 0 ? static_cast<hrt_abstime>(1e6 / rate) : 0;
  for (long long k = 0; k < count; ++k) {
    if (k > 0 && period > 0) sh.wait(period);
    if (!stamped) {
      const uint64_t now = hrt_absolute_time();
      std::memcpy(bytes, &now, sizeof now);
    }
    node->publish(buffer.data());
  }
  node->remove_publisher();
  return 0;
}

int uorb_command(platform::Shell &sh, const platform::Args &args) {
  if (args.size() >= 2 && args[1] == "publish") return publish_command(sh, args);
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
  constexpr hrt_abstime kRefreshPeriod = 1_s;
  for (long long shown = 0; refreshes == 0 || shown < refreshes; ++shown) {
    if (sh.can_be_interrupted()) {
      sh.out() << "\033[2J\033[H";  // clear the terminal and home the cursor, like PX4's top
    }
    table.print(sh.out());
    sh.out() << std::flush;
    if (refreshes != 0 && shown + 1 == refreshes) {
      break;
    }
    if (sh.wait_until([&sh] { return sh.interrupted(); }, kRefreshPeriod, 10_ms)) {
      break;
    }
  }
  return 0;
}

}  // namespace

void register_commands(platform::Shell &shell) {
  shell.add_command("listener", "print samples of a topic by field", listener);
  shell.add_command("uorb", "uorb top [-1] [-n N]: topics, instances, rates, subscribers (refreshing); uorb publish: a sample by field", uorb_command);
}

}  // namespace uORB
