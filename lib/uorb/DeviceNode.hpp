#pragma once
// One topic instance on the bus: a ring of `o_queue` slots, each a sequence-locked message.
//
// Memory-ordering argument (why reads are lock-free and never see a torn message):
//  - A slot holds the message as 64-bit words, each a std::atomic<uint64_t> accessed with
//    relaxed loads and stores, plus a sequence word `seq`. The publication with generation g
//    (g = 1, 2, ...) goes to slot (g - 1) % Q and sets seq = 2g - 1 while writing, 2g when done.
//  - Writer: seq.store(2g - 1, relaxed); fence(release); words.store(relaxed)...;
//    seq.store(2g, release); generation.store(g, release).
//    The release fence orders the odd seq before every word store; the release store of 2g
//    orders every word store before it; the release store of `generation` publishes the slot.
//  - Reader of generation w: generation.load(acquire) >= w, so the writer's seq = 2w is
//    visible or overwritten by a later one. s1 = seq.load(acquire); words.load(relaxed)...;
//    fence(acquire); s2 = seq.load(relaxed). If s1 == s2 == 2w, no writer touched the slot
//    while we copied: any word store of a later writer is preceded (release fence) by its odd
//    seq store, and would make the acquire fence see s2 != s1. Otherwise the slot was reused
//    (the reader fell behind by a whole queue): it skips forward and counts what it lost.
//  The payload copy: the C++ standard has no race-free bulk copy for seqlocks yet (P1478,
//  atomic_load_per_byte_memcpy, proposes one). Builds under ThreadSanitizer copy word by word
//  with relaxed atomic_ref loads and stores, which is race-free by the letter of the memory
//  model, so TSan checks the protocol itself. Other builds use memcpy, as every production
//  seqlock does (Linux, Folly): a copy that overlapped a write is detected by the sequence
//  check and discarded, and the acquire fence keeps the compiler from moving the copy past it.
//  - Publishers of the same instance are serialised by a spin flag held only for the copy; the
//    normal case (one publisher) never contends, and subscribers never take it.
//  - Callbacks: publishers bump `callbacks_in_flight_` (seq_cst) before reading the callback
//    slots; unregistration nulls its slot (seq_cst) and then waits for in-flight to drain, so a
//    callback is never invoked after unregister returns.
// Memory: the ring is allocated once, at the first advertise; publish never allocates.

#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <memory>

#include "platform/time.hpp"
#include "uorb/orb_metadata.hpp"

namespace uORB {

inline constexpr uint8_t ORB_MULTI_MAX_INSTANCES = 4;

class SubscriptionCallback;

class DeviceNode {
 public:
  DeviceNode(const orb_metadata *meta, uint8_t instance);
  DeviceNode(const DeviceNode &) = delete;
  DeviceNode &operator=(const DeviceNode &) = delete;

  const orb_metadata *meta() const { return meta_; }
  uint8_t instance() const { return instance_; }
  uint8_t queue_size() const { return meta_->o_queue; }

  // Allocates the ring (first time only) and counts a publisher.
  void add_publisher();
  void remove_publisher();
  int publisher_count() const { return publishers_.load(std::memory_order_relaxed); }
  // Claims the node for a PublicationMulti: true if it had no publisher.
  bool try_claim_exclusive();

  void add_subscriber() { subscribers_.fetch_add(1, std::memory_order_relaxed); }
  void remove_subscriber() { subscribers_.fetch_sub(1, std::memory_order_relaxed); }
  int subscriber_count() const { return subscribers_.load(std::memory_order_relaxed); }

  // Publications so far; the latest is generation().
  uint64_t generation() const { return generation_.load(std::memory_order_acquire); }
  bool advertised() const { return publisher_count() > 0 || generation() > 0; }

  // Copies o_size bytes from data into the next slot and wakes callbacks. Requires a publisher.
  bool publish(const void *data);

  // Copies the sample with generation `*want` into dst. If it was overwritten (the reader fell
  // behind), copies the oldest sample still retained instead, adds the skipped count to *lost
  // and moves *want to what was copied. Returns false if nothing was ever published.
  bool read(uint64_t *want, void *dst, uint32_t *lost) const;
  // Copies the latest sample; returns its generation (0: nothing published).
  uint64_t read_latest(void *dst) const;

  // Forgets every sample (generation back to 0). Tests only, with no publisher running.
  void clear_for_tests();

  bool register_callback(SubscriptionCallback *cb);
  void unregister_callback(SubscriptionCallback *cb);

 private:
  static constexpr size_t kMaxCallbacks = 16;
  uint64_t *slot(uint64_t generation) const {
    return ring_.get() + ((generation - 1) & (queue_size() - 1U)) * (words_ + 1);
  }
  bool read_slot(uint64_t generation, void *dst) const;

  const orb_metadata *meta_;
  const uint8_t instance_;
  const size_t words_;
  std::unique_ptr<uint64_t[]> ring_;  // per slot: sequence word, then the message words
  std::atomic<uint64_t> generation_{0};
  std::atomic_flag write_lock_ = ATOMIC_FLAG_INIT;
  std::atomic<int> publishers_{0};
  std::atomic<int> subscribers_{0};
  std::atomic<bool> exclusive_{false};
  std::atomic<int> callback_count_{0};
  std::atomic<int> callbacks_in_flight_{0};
  std::array<std::atomic<SubscriptionCallback *>, kMaxCallbacks> callbacks_{};
};

// The registry of all nodes: topic id x instance. Nodes live until the process ends (or a test
// resets the bus), so a pointer to a node never dangles.
class Manager {
 public:
  static Manager &instance();
  // The node if it exists, else nullptr. Lock-free.
  DeviceNode *node(const orb_metadata *meta, uint8_t instance) const;
  // The node, created if needed (does not advertise).
  DeviceNode *get_or_create(const orb_metadata *meta, uint8_t instance);
  // Number of instances that exist for a topic.
  uint8_t instance_count(const orb_metadata *meta) const;
  // Grows every time a node (topic instance) is created: a reader that waits for instances to
  // appear rescans only when it changed.
  uint32_t nodes_created() const { return nodes_created_.load(std::memory_order_acquire); }
  // Empties every node (no samples, generation 0). Nodes are kept, so publications and
  // subscriptions that outlive a test (e.g. a static one) stay valid. Tests only.
  void reset_for_tests();

 private:
  Manager();
  std::unique_ptr<std::atomic<DeviceNode *>[]> nodes_;
  std::atomic<uint32_t> nodes_created_{0};
};

}  // namespace uORB
