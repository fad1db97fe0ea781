#pragma once
// Publishing side of the bus, shaped like PX4's uORB::Publication / PublicationMulti.
// A publication advertises lazily (at its first publish, or explicitly with advertise()), which
// allocates the topic's ring once; publish() then never allocates and never waits for
// subscribers.

#include <cstdint>
#include <type_traits>

#include "uorb/DeviceNode.hpp"
#include "uorb/TypeCheck.hpp"

namespace uORB {

class PublicationBase {
 public:
  bool advertised() const { return node_ != nullptr; }
  uint8_t get_instance() const { return node_ ? node_->instance() : 0; }
  const orb_metadata *get_topic() const { return meta_; }

 protected:
  explicit PublicationBase(const orb_metadata *meta) : meta_(meta) {}
  ~PublicationBase() {
    if (node_) {
      node_->remove_publisher();
    }
  }
  PublicationBase(const PublicationBase &) = delete;
  PublicationBase &operator=(const PublicationBase &) = delete;

  bool advertise_instance(uint8_t instance) {
    if (node_) {
      return true;
    }
    DeviceNode *n = Manager::instance().get_or_create(meta_, instance);
    if (n == nullptr) {
      return false;
    }
    n->add_publisher();
    node_ = n;
    return true;
  }
  bool advertise_multi() {
    if (node_) {
      return true;
    }
    for (uint8_t i = 0; i < ORB_MULTI_MAX_INSTANCES; ++i) {
      DeviceNode *n = Manager::instance().get_or_create(meta_, i);
      if (n != nullptr && n->try_claim_exclusive()) {
        n->add_publisher();
        node_ = n;
        return true;
      }
    }
    return false;  // every instance has a publisher
  }

  const orb_metadata *meta_;
  DeviceNode *node_{nullptr};
  std::atomic<bool> type_error_reported_{false};
};

// Publishes to instance 0 of a topic; several Publications of one topic share that instance.
template <typename T>
class Publication : public PublicationBase {
 public:
  explicit Publication(const orb_metadata *meta) : PublicationBase(meta) {}
  bool advertise() {
    return message_type_matches<T>(meta_, type_error_reported_, "Publication::advertise") && advertise_instance(0);
  }
  // Refuses (false, reported once) a T whose size is not the topic's: nothing is published.
  bool publish(const T &data) {
    if (!message_type_matches<T>(meta_, type_error_reported_, "Publication::publish")) {
      return false;
    }
    if (!node_ && !advertise()) {
      return false;
    }
    return node_->publish(&data);
  }
};

// Publishes to the first instance without a publisher (e.g. one per sensor).
template <typename T>
class PublicationMulti : public PublicationBase {
 public:
  explicit PublicationMulti(const orb_metadata *meta) : PublicationBase(meta) {}
  bool advertise() {
    return message_type_matches<T>(meta_, type_error_reported_, "PublicationMulti::advertise") && advertise_multi();
  }
  // Refuses (false, reported once) a T whose size is not the topic's: nothing is published.
  bool publish(const T &data) {
    if (!message_type_matches<T>(meta_, type_error_reported_, "PublicationMulti::publish")) {
      return false;
    }
    if (!node_ && !advertise()) {
      return false;
    }
    return node_->publish(&data);
  }
};

}  // namespace uORB
