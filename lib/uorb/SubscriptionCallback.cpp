#include "uorb/SubscriptionCallback.hpp"

namespace uORB {

bool SubscriptionCallback::registerCallback() {
  if (registered_) {
    return true;
  }
  DeviceNode *n = Manager::instance().get_or_create(meta_, instance_);
  if (n == nullptr) {
    return false;
  }
  subscribe();
  if (!n->register_callback(this)) {
    return false;
  }
  registered_ = true;
  return true;
}

void SubscriptionCallback::unregisterCallback() {
  if (registered_ && node_) {
    node_->unregister_callback(this);
  }
  registered_ = false;
}

}  // namespace uORB
