#pragma once
// A digest of everything published on the bus, sampled after every simulation step: two runs
// with the same seed must produce the same digest. Wall-clock measurements are left out: the
// cpuload topic and every field named compute_time_us (the project's convention for them) are
// the only legitimate difference between two lockstep runs.

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "uorb/DeviceNode.hpp"
#include "uorb/message_format.hpp"
#include "uorb/topics/uorb_topics.hpp"

namespace omnindt::test {

class TopicDigest {
 public:
  void sample() {
    for (size_t t = 0; t < uORB::kTopicCount; ++t) {
      const orb_metadata *meta = uORB::topics()[t];
      if (std::strcmp(meta->o_name, "cpuload") == 0) continue;
      for (uint8_t i = 0; i < uORB::ORB_MULTI_MAX_INSTANCES; ++i) {
        const uORB::DeviceNode *node = uORB::Manager::instance().node(meta, i);
        if (node == nullptr) continue;
        const uint64_t g = node->generation();
        uint64_t &seen = last_[t * uORB::ORB_MULTI_MAX_INSTANCES + i];
        if (g == 0 || g == seen) continue;
        seen = g;
        buffer_.assign(meta->o_size / 8 + 1, 0);
        node->read_latest(buffer_.data());
        blank_wall_clock_fields(meta, buffer_.data());
        mix(hash_, &t, sizeof(t));
        mix(hash_, &i, sizeof(i));
        mix(hash_, &g, sizeof(g));
        mix(hash_, buffer_.data(), meta->o_size);
        mix(per_topic_[t], buffer_.data(), meta->o_size);
        ++samples_;
      }
    }
  }
  uint64_t value() const { return hash_; }
  uint64_t samples() const { return samples_; }
  // Names of the topics whose content differs from `other`'s: what to look at when runs differ.
  std::string differing_topics(const TopicDigest &other) const {
    std::string names;
    for (size_t t = 0; t < uORB::kTopicCount; ++t) {
      if (per_topic_[t] != other.per_topic_[t]) names += std::string(uORB::topics()[t]->o_name) + " ";
    }
    return names;
  }

 private:
  static void mix(uint64_t &hash, const void *data, size_t n) {
    const auto *p = static_cast<const unsigned char *>(data);
    for (size_t k = 0; k < n; ++k) {
      hash ^= p[k];
      hash *= 1099511628211ULL;  // FNV-1a
    }
  }
  static void blank_wall_clock_fields(const orb_metadata *meta, void *data) {
    if (std::strstr(meta->o_fields, "compute_time_us") == nullptr) return;
    // The topics with this field have no nested types, so the table parses without sizes.
    const omnindt::Expected<std::vector<uORB::FieldDescription>> fields = uORB::parse_fields(meta->o_fields, nullptr);
    if (!fields) return;
    for (const auto &f : fields.value()) {
      if (f.name == "compute_time_us") std::memset(static_cast<char *>(data) + f.offset, 0, f.element_size);
    }
  }

  uint64_t hash_{1469598103934665603ULL};
  uint64_t samples_{0};
  std::vector<uint64_t> buffer_;
  std::vector<uint64_t> per_topic_ = std::vector<uint64_t>(uORB::kTopicCount, 1469598103934665603ULL);
  std::vector<uint64_t> last_ = std::vector<uint64_t>(uORB::kTopicCount * uORB::ORB_MULTI_MAX_INSTANCES, 0);
};

}  // namespace omnindt::test
