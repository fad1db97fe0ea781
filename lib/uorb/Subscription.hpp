#pragma once
// Subscribing side of the bus, shaped like PX4's uORB::Subscription.
//
// A subscription may be created before anyone advertises: it binds to the topic's node when the
// node appears. On binding, the latest sample (if any) counts as unread. For queued topics
// (ORB_QUEUE_LENGTH > 1) update() returns samples one by one, oldest unread first; a subscriber
// that fell more than a queue behind gets the oldest retained sample, and lost() tells how many
// it missed. For single-slot topics update() returns the latest and lost() counts what it
// skipped. Reads are lock-free (see DeviceNode.hpp).

#include <atomic>
#include <cstdint>

#include "platform/time.hpp"
#include "uorb/DeviceNode.hpp"
#include "uorb/TypeCheck.hpp"

namespace uORB {

class Subscription {
 public:
  // A subscription made before the first publication receives everything from the first
  // sample on; one made later starts at the latest sample.
  explicit Subscription(const orb_metadata *meta, uint8_t instance = 0) : meta_(meta), instance_(instance) {
    subscribe();
  }
  ~Subscription() { unsubscribe(); }
  Subscription(const Subscription &) = delete;
  Subscription &operator=(const Subscription &) = delete;

  bool subscribe();
  void unsubscribe();
  bool subscribed() const { return node_ != nullptr; }
  bool advertised();

  bool updated();
  // Copies the next unread sample; false if there is none.
  bool update(void *dst);
  // Copies the latest sample, read or not; false if nothing was ever published.
  bool copy(void *dst);

  // Typed forms: refuse (false, reported once) a struct whose size is not the topic's.
  template <typename T>
  bool update(T *dst) {
    return type_matches<T>("Subscription::update") && update(static_cast<void *>(dst));
  }
  template <typename T>
  bool copy(T *dst) {
    return type_matches<T>("Subscription::copy") && copy(static_cast<void *>(dst));
  }

  uint32_t lost() const { return lost_; }
  uint8_t get_instance() const { return instance_; }
  const orb_metadata *get_topic() const { return meta_; }
  // Rebinds to another instance; its latest sample counts as unread.
  bool ChangeInstance(uint8_t instance);
  uint64_t last_generation() const { return last_generation_; }

 protected:
  template <typename T>
  bool type_matches(const char *accessor) {
    return message_type_matches<T>(meta_, type_error_reported_, accessor);
  }

  const orb_metadata *meta_;
  uint8_t instance_;
  DeviceNode *node_{nullptr};
  uint64_t last_generation_{0};
  uint32_t lost_{0};
  bool existed_before_topic_{false};
  std::atomic<bool> type_error_reported_{false};
};

// A subscription that reports updates at most once per interval (PX4's SubscriptionInterval),
// e.g. parameter_update at 1 s.
class SubscriptionInterval {
 public:
  SubscriptionInterval(const orb_metadata *meta, hrt_abstime interval_us = 0, uint8_t instance = 0)
      : sub_(meta, instance), interval_us_(interval_us) {}

  bool updated() {
    if (!sub_.updated()) {
      return false;
    }
    return last_update_ == 0 || hrt_elapsed_time(&last_update_) >= interval_us_;
  }
  bool update(void *dst) {
    if (updated() && sub_.update(dst)) {
      mark_updated();
      return true;
    }
    return false;
  }
  bool copy(void *dst) { return sub_.copy(dst); }
  // Typed forms: checked against the topic's size like Subscription's (a mismatch consumes
  // nothing and does not restart the interval).
  template <typename T>
  bool update(T *dst) {
    return message_type_matches<T>(sub_.get_topic(), type_error_reported_, "SubscriptionInterval::update") &&
           update(static_cast<void *>(dst));
  }
  template <typename T>
  bool copy(T *dst) {
    return sub_.copy(dst);
  }
  const orb_metadata *get_topic() const { return sub_.get_topic(); }
  bool advertised() { return sub_.advertised(); }
  void set_interval_us(hrt_abstime interval) { interval_us_ = interval; }
  hrt_abstime get_interval_us() const { return interval_us_; }

 private:
  void mark_updated() {
    // Keep the phase: next window starts at the previous boundary if we are late by less than
    // one interval, so a 1 s interval stays 1 s on average.
    const hrt_abstime now = hrt_absolute_time();
    if (last_update_ != 0 && interval_us_ > 0 && now - last_update_ < 2 * interval_us_) {
      last_update_ += interval_us_;
    } else {
      last_update_ = now;
    }
    if (last_update_ == 0) {
      last_update_ = 1;
    }
  }
  Subscription sub_;
  std::atomic<bool> type_error_reported_{false};
  hrt_abstime interval_us_;
  hrt_abstime last_update_{0};
};

}  // namespace uORB
