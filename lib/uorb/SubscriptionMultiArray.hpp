#pragma once
// The instances 0..N-1 of one multi-instance topic as one object (PX4's
// SubscriptionMultiArray), instead of a hand-built array of Subscriptions: e.g. every
// external_wrench_feedforward source, however many publish. Each element is a Subscription of
// its instance (binds when that instance appears); T is the topic's message, checked against
// the topic's size like every typed accessor.

#include <array>
#include <cstdint>
#include <utility>

#include "uorb/Subscription.hpp"

namespace uORB {

template <typename T, uint8_t N = ORB_MULTI_MAX_INSTANCES>
class SubscriptionMultiArray {
 public:
  static_assert(N > 0 && N <= ORB_MULTI_MAX_INSTANCES, "a topic has at most ORB_MULTI_MAX_INSTANCES instances");

  explicit SubscriptionMultiArray(const orb_metadata *meta)
      : SubscriptionMultiArray(meta, std::make_integer_sequence<uint8_t, N>{}) {}

  static constexpr uint8_t size() { return N; }
  const orb_metadata *get_topic() const { return subs_[0].get_topic(); }

  Subscription &operator[](uint8_t instance) { return subs_[instance]; }
  const Subscription &operator[](uint8_t instance) const { return subs_[instance]; }
  auto begin() { return subs_.begin(); }
  auto end() { return subs_.end(); }

  // Copies instance's next unread sample; false if none (or instance >= N).
  bool update(uint8_t instance, T *dst) { return instance < N && subs_[instance].update(dst); }
  bool copy(uint8_t instance, T *dst) { return instance < N && subs_[instance].copy(dst); }

  // True if any instance has a publisher or a sample.
  bool advertised() { return advertised_count() > 0; }
  uint8_t advertised_count() {
    uint8_t count = 0;
    for (Subscription &s : subs_) count += s.advertised() ? 1 : 0;
    return count;
  }
  // True if any instance has an unread sample.
  bool updated() {
    for (Subscription &s : subs_) {
      if (s.updated()) return true;
    }
    return false;
  }

 private:
  template <uint8_t... I>
  SubscriptionMultiArray(const orb_metadata *meta, std::integer_sequence<uint8_t, I...>) : subs_{{Subscription(meta, I)...}} {}

  std::array<Subscription, N> subs_;
};

}  // namespace uORB
