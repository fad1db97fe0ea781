#include "uorb/DeviceNode.hpp"

#include <mutex>
#include <thread>

#include "uorb/SubscriptionCallback.hpp"
#include "uorb/topics/uorb_topics.hpp"

namespace uORB {
namespace {

#if defined(__SANITIZE_THREAD__)
// ThreadSanitizer does not model fences: order every payload word itself instead (release
// stores after the odd sequence, acquire loads before the re-check), which implies the same
// happens-before edges as the fences.
void fence_release() {}
void fence_acquire() {}
void copy_in(uint64_t *dst, const void *src, size_t words) {
  const auto *bytes = static_cast<const unsigned char *>(src);
  for (size_t i = 0; i < words; ++i) {
    uint64_t w;
    std::memcpy(&w, bytes + 8 * i, 8);
    std::atomic_ref<uint64_t>(dst[i]).store(w, std::memory_order_release);
  }
}
void copy_out(void *dst, uint64_t *src, size_t words) {
  auto *bytes = static_cast<unsigned char *>(dst);
  for (size_t i = 0; i < words; ++i) {
    const uint64_t w = std::atomic_ref<uint64_t>(src[i]).load(std::memory_order_acquire);
    std::memcpy(bytes + 8 * i, &w, 8);
  }
}
#else
void fence_release() { std::atomic_thread_fence(std::memory_order_release); }
void fence_acquire() { std::atomic_thread_fence(std::memory_order_acquire); }
void copy_in(uint64_t *dst, const void *src, size_t words) { std::memcpy(dst, src, 8 * words); }
void copy_out(void *dst, const uint64_t *src, size_t words) { std::memcpy(dst, src, 8 * words); }
#endif

std::atomic_ref<uint64_t> seq_of(uint64_t *slot) { return std::atomic_ref<uint64_t>(*slot); }

}  // namespace

DeviceNode::DeviceNode(const orb_metadata *meta, uint8_t instance)
    : meta_(meta), instance_(instance), words_(meta->o_size / 8) {}

namespace {
std::mutex &manager_mutex() {
  static std::mutex m;
  return m;
}
}  // namespace

void DeviceNode::add_publisher() {
  {
    std::lock_guard lock(manager_mutex());
    if (!ring_) {
      ring_.reset(new uint64_t[static_cast<size_t>(queue_size()) * (words_ + 1)]());
    }
  }
  publishers_.fetch_add(1, std::memory_order_acq_rel);
}

void DeviceNode::remove_publisher() {
  if (publishers_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
    exclusive_.store(false, std::memory_order_release);
  }
}

bool DeviceNode::try_claim_exclusive() {
  std::lock_guard lock(manager_mutex());
  if (publishers_.load() > 0 || exclusive_.load()) {
    return false;
  }
  exclusive_.store(true);
  return true;
}

bool DeviceNode::publish(const void *data) {
  if (!ring_) {
    return false;  // not advertised
  }
  while (write_lock_.test_and_set(std::memory_order_acquire)) {
    std::this_thread::yield();  // another publisher of this instance is mid-copy
  }
  const uint64_t g = generation_.load(std::memory_order_relaxed) + 1;
  uint64_t *s = slot(g);
  seq_of(s).store(2 * g - 1, std::memory_order_relaxed);
  fence_release();
  copy_in(s + 1, data, words_);
  seq_of(s).store(2 * g, std::memory_order_release);
  generation_.store(g, std::memory_order_release);
  write_lock_.clear(std::memory_order_release);

  if (callback_count_.load(std::memory_order_relaxed) > 0) {
    callbacks_in_flight_.fetch_add(1, std::memory_order_seq_cst);
    for (auto &slot_cb : callbacks_) {
      if (SubscriptionCallback *cb = slot_cb.load(std::memory_order_seq_cst)) {
        cb->call();
      }
    }
    callbacks_in_flight_.fetch_sub(1, std::memory_order_seq_cst);
  }
  return true;
}

bool DeviceNode::read_slot(uint64_t generation, void *dst) const {
  uint64_t *s = slot(generation);
  const uint64_t s1 = seq_of(s).load(std::memory_order_acquire);
  if (s1 != 2 * generation) {
    return false;
  }
  copy_out(dst, s + 1, words_);
  fence_acquire();
  return seq_of(s).load(std::memory_order_relaxed) == s1;
}

bool DeviceNode::read(uint64_t *want, void *dst, uint32_t *lost) const {
  for (;;) {
    const uint64_t g = generation();
    if (g == 0) {
      return false;
    }
    uint64_t w = *want;
    const uint64_t oldest = g > queue_size() ? g - queue_size() + 1 : 1;
    if (w < oldest) {
      w = oldest;
    }
    if (w > g) {
      w = g;
    }
    if (read_slot(w, dst)) {
      if (w > *want && lost != nullptr) {
        *lost += static_cast<uint32_t>(w - *want);
      }
      *want = w;
      return true;
    }
    // Overwritten while we looked: the ring moved on; try again from the new oldest.
  }
}

uint64_t DeviceNode::read_latest(void *dst) const {
  for (;;) {
    const uint64_t g = generation();
    if (g == 0) {
      return 0;
    }
    if (read_slot(g, dst)) {
      return g;
    }
  }
}

bool DeviceNode::register_callback(SubscriptionCallback *cb) {
  for (auto &slot_cb : callbacks_) {
    SubscriptionCallback *expected = nullptr;
    if (slot_cb.compare_exchange_strong(expected, cb, std::memory_order_seq_cst)) {
      callback_count_.fetch_add(1, std::memory_order_seq_cst);
      return true;
    }
  }
  return false;
}

void DeviceNode::unregister_callback(SubscriptionCallback *cb) {
  for (auto &slot_cb : callbacks_) {
    SubscriptionCallback *expected = cb;
    if (slot_cb.compare_exchange_strong(expected, nullptr, std::memory_order_seq_cst)) {
      callback_count_.fetch_sub(1, std::memory_order_seq_cst);
    }
  }
  while (callbacks_in_flight_.load(std::memory_order_seq_cst) != 0) {
    std::this_thread::yield();
  }
}

// ---------------------------------------------------------------------------------------------

Manager &Manager::instance() {
  // Never destroyed: publications and subscriptions with static storage may outlive any other
  // static, and must find their node at exit. The registry stays reachable, so its nodes are
  // not leaks (LeakSanitizer reports only unreachable memory).
  static Manager *const manager = new Manager;
  return *manager;
}

Manager::Manager() : nodes_(new std::atomic<DeviceNode *>[kTopicCount * ORB_MULTI_MAX_INSTANCES]()) {}

DeviceNode *Manager::node(const orb_metadata *meta, uint8_t instance) const {
  if (instance >= ORB_MULTI_MAX_INSTANCES) {
    return nullptr;
  }
  return nodes_[meta->o_id * ORB_MULTI_MAX_INSTANCES + instance].load(std::memory_order_acquire);
}

DeviceNode *Manager::get_or_create(const orb_metadata *meta, uint8_t instance) {
  if (instance >= ORB_MULTI_MAX_INSTANCES) {
    return nullptr;
  }
  if (DeviceNode *n = node(meta, instance)) {
    return n;
  }
  std::lock_guard lock(manager_mutex());
  auto &slot = nodes_[meta->o_id * ORB_MULTI_MAX_INSTANCES + instance];
  if (DeviceNode *n = slot.load(std::memory_order_acquire)) {
    return n;
  }
  auto *n = new DeviceNode(meta, instance);
  slot.store(n, std::memory_order_release);
  nodes_created_.fetch_add(1, std::memory_order_acq_rel);
  return n;
}

uint8_t Manager::instance_count(const orb_metadata *meta) const {
  uint8_t count = 0;
  for (uint8_t i = 0; i < ORB_MULTI_MAX_INSTANCES; ++i) {
    if (DeviceNode *n = node(meta, i); n != nullptr && n->advertised()) {
      count = static_cast<uint8_t>(i + 1);
    }
  }
  return count;
}

void DeviceNode::clear_for_tests() {
  generation_.store(0);
  if (ring_) {
    std::memset(ring_.get(), 0, sizeof(uint64_t) * queue_size() * (words_ + 1));
  }
}

void Manager::reset_for_tests() {
  std::lock_guard lock(manager_mutex());
  for (size_t i = 0; i < kTopicCount * ORB_MULTI_MAX_INSTANCES; ++i) {
    if (DeviceNode *n = nodes_[i].load()) {
      n->clear_for_tests();
    }
  }
}

}  // namespace uORB
