#pragma once
// A subscription that schedules a work item on every publication (PX4's
// SubscriptionCallbackWorkItem). registerCallback() works before the topic is advertised: it
// creates the node and waits there. An optional minimum interval drops wake-ups that come
// faster than the consumer needs (the data is still read by update()).

#include "platform/work_queue.hpp"
#include "uorb/Subscription.hpp"

namespace uORB {

class SubscriptionCallback : public Subscription {
 public:
  SubscriptionCallback(const orb_metadata *meta, hrt_abstime min_interval_us = 0, uint8_t instance = 0)
      : Subscription(meta, instance), min_interval_us_(min_interval_us) {}
  virtual ~SubscriptionCallback() { unregisterCallback(); }
  SubscriptionCallback(const SubscriptionCallback &) = delete;
  SubscriptionCallback &operator=(const SubscriptionCallback &) = delete;

  bool registerCallback();
  void unregisterCallback();
  bool registered() const { return registered_; }

  // Called by the publisher's thread, after the sample is in place.
  virtual void call() = 0;

 protected:
  bool interval_elapsed() {
    if (min_interval_us_ == 0) {
      return true;
    }
    const hrt_abstime now = hrt_absolute_time();
    const hrt_abstime last = last_call_.load(std::memory_order_relaxed);
    if (last == 0 || now - last >= min_interval_us_) {
      last_call_.store(now, std::memory_order_relaxed);
      return true;
    }
    return false;
  }

 private:
  hrt_abstime min_interval_us_;
  std::atomic<hrt_abstime> last_call_{0};  // publishers of several threads may call
  bool registered_{false};
};

class SubscriptionCallbackWorkItem : public SubscriptionCallback {
 public:
  SubscriptionCallbackWorkItem(platform::WorkItem *item, const orb_metadata *meta, uint8_t instance = 0)
      : SubscriptionCallback(meta, 0, instance), item_(item) {}
  void call() override {
    if (interval_elapsed()) {
      item_->ScheduleNow();
    }
  }

 private:
  platform::WorkItem *item_;
};

}  // namespace uORB
