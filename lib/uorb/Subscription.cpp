#include "uorb/Subscription.hpp"

namespace uORB {

bool Subscription::subscribe() {
  if (node_) {
    return true;
  }
  // Only bind to nodes that exist: a subscriber alone does not create topics (uorb top stays
  // truthful), but it binds as soon as a publisher or a callback creates the node.
  DeviceNode *n = Manager::instance().node(meta_, instance_);
  if (n == nullptr) {
    existed_before_topic_ = true;
    return false;
  }
  n->add_subscriber();
  node_ = n;
  const uint64_t g = n->generation();
  last_generation_ = (g > 0 && !existed_before_topic_) ? g - 1 : 0;
  return true;
}

void Subscription::unsubscribe() {
  if (node_) {
    node_->remove_subscriber();
    node_ = nullptr;
  }
}

bool Subscription::advertised() {
  if (!node_ && !subscribe()) {
    return false;
  }
  return node_->advertised();
}

bool Subscription::updated() {
  if (!node_ && !subscribe()) {
    return false;
  }
  return node_->generation() != last_generation_;
}

bool Subscription::update(void *dst) {
  if (!updated()) {
    return false;
  }
  uint64_t want = last_generation_ + 1;
  if (node_->queue_size() == 1) {
    // Single slot: the latest is the only sample there is.
    const uint64_t g = node_->read_latest(dst);
    if (g == 0) {
      return false;
    }
    if (g > want) {
      lost_ += static_cast<uint32_t>(g - want);
    }
    last_generation_ = g;
    return true;
  }
  if (!node_->read(&want, dst, &lost_)) {
    return false;
  }
  last_generation_ = want;
  return true;
}

bool Subscription::copy(void *dst) {
  if (!node_ && !subscribe()) {
    return false;
  }
  return node_->read_latest(dst) != 0;
}

bool Subscription::ChangeInstance(uint8_t instance) {
  if (instance >= ORB_MULTI_MAX_INSTANCES) {
    return false;
  }
  unsubscribe();
  instance_ = instance;
  last_generation_ = 0;
  existed_before_topic_ = false;
  subscribe();
  return true;
}

}  // namespace uORB
