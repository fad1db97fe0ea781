#pragma once
// Work items and the executors that run them (PX4's px4_work_queue, reshaped).
//
// A WorkItem is a unit of work with a Run() method, bound to a named, prioritised work queue
// configuration. Code schedules it with ScheduleNow() (e.g. from a uORB callback),
// ScheduleDelayed() or ScheduleOnInterval(). Who runs it is the process-wide Executor:
//  - ThreadedExecutor: one thread per work queue (real time, as on hardware); a timer thread
//    fires delayed and periodic items.
//  - LockstepExecutor: every item of the image in one thread, in a deterministic order
//    (higher queue priority first, then first scheduled first), while virtual time is advanced
//    explicitly by run_until(). Same inputs, same order, same outputs, byte for byte.
// An item is queued at most once: ScheduleNow() on an already queued item is a no-op, as in PX4.

#include <atomic>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "platform/perf_counter.hpp"
#include "platform/time.hpp"

namespace platform {

struct wq_config_t {
  const char *name;
  int priority;  // higher runs first; also the thread priority order on the threaded executor
};

namespace wq_configurations {
inline constexpr wq_config_t sim{"wq:sim", 100};          // simulator step: owns lockstep time
inline constexpr wq_config_t rate_ctrl{"wq:rate_ctrl", 90};  // allocation, rate control
inline constexpr wq_config_t attitude_ctrl{"wq:attitude_ctrl", 85};
inline constexpr wq_config_t nav_and_controllers{"wq:nav_and_controllers", 80};  // estimator, position
inline constexpr wq_config_t arm_ctrl{"wq:arm_ctrl", 75};  // arm interaction control, F/T
inline constexpr wq_config_t hp_default{"wq:hp_default", 60};
inline constexpr wq_config_t lp_default{"wq:lp_default", 20};
inline constexpr wq_config_t test1{"wq:test1", 50};
inline constexpr wq_config_t test2{"wq:test2", 40};
}  // namespace wq_configurations

class Executor;

class WorkItem {
 public:
  WorkItem(const char *name, const wq_config_t &config);
  virtual ~WorkItem();
  WorkItem(const WorkItem &) = delete;
  WorkItem &operator=(const WorkItem &) = delete;

  // Queue Run() as soon as possible. Thread-safe, never blocks on the item itself.
  void ScheduleNow();
  // Run once, delay_us from now.
  void ScheduleDelayed(hrt_abstime delay_us);
  // Run every interval_us, first after delay_us (0: one interval from now).
  void ScheduleOnInterval(hrt_abstime interval_us, hrt_abstime delay_us = 0);
  // Cancel the timer and a pending run.
  void ScheduleClear();
  // Detach from the executor for good: later Schedule*() calls are ignored, and a Run() in
  // progress on another thread is waited for. Call it before destroying what Run() uses.
  void Deinit();

  const char *ItemName() const { return name_; }
  const wq_config_t &config() const { return config_; }
  uint64_t run_count() const { return run_perf_.events(); }
  const PerfCounter &run_perf() const { return run_perf_; }
  const PerfCounter &interval_perf() const { return interval_perf_; }

 protected:
  virtual void Run() = 0;

 private:
  friend class Executor;
  friend class LockstepExecutor;
  friend class ThreadedExecutor;
  void run_from_executor();

  const char *name_;
  const wq_config_t &config_;
  std::atomic<bool> queued_{false};
  std::atomic<bool> running_{false};
  std::atomic<bool> stopped_{false};
  std::atomic<void *> queue_cache_{nullptr};  // the threaded executor's queue for this item
  PerfCounter run_perf_;
  PerfCounter interval_perf_;
};

// PX4 spells the timer-capable item ScheduledWorkItem; every WorkItem here has timers.
using ScheduledWorkItem = WorkItem;

class Executor {
 public:
  virtual ~Executor() = default;
  virtual void schedule_now(WorkItem *item) = 0;
  // first_deadline in platform time; interval 0 = one-shot.
  virtual void schedule_timer(WorkItem *item, hrt_abstime first_deadline, hrt_abstime interval) = 0;
  virtual void cancel(WorkItem *item) = 0;
  // Removes every trace of the item; waits if it is running on another thread.
  virtual void remove(WorkItem *item) = 0;
  virtual void print_status(std::ostream &out) = 0;
  virtual bool is_lockstep() const = 0;

 protected:
  static void run_item(WorkItem *item) { item->run_from_executor(); }
  static bool claim(WorkItem *item) { return !item->queued_.exchange(true, std::memory_order_acq_rel); }
  static void unclaim(WorkItem *item) { item->queued_.store(false, std::memory_order_release); }
};

// The process-wide executor. Until one is installed a threaded executor is created on first use.
Executor &executor();
// Installs `e` (not owned) as the executor; nullptr restores the default. For boot and tests,
// while no work item is scheduled.
void set_executor(Executor *e);

// Runs every item in the caller's thread, in deterministic order, as virtual time advances.
class LockstepExecutor final : public Executor {
 public:
  // Switches the platform clock to lockstep at start_us.
  explicit LockstepExecutor(hrt_abstime start_us = 0);
  ~LockstepExecutor() override;

  void schedule_now(WorkItem *item) override;
  void schedule_timer(WorkItem *item, hrt_abstime first_deadline, hrt_abstime interval) override;
  void cancel(WorkItem *item) override;
  void remove(WorkItem *item) override;
  void print_status(std::ostream &out) override;
  bool is_lockstep() const override { return true; }

  // Runs all ready items and every timer due up to t_end, advancing the clock to each deadline
  // in turn, and leaves the clock at t_end. Returns the number of Run() calls.
  uint64_t run_until(hrt_abstime t_end);
  // Runs the items that are ready now, without advancing time.
  uint64_t run_ready();
  // Deadline of the earliest timer, or UINT64_MAX.
  hrt_abstime next_deadline();

 private:
  struct Ready {
    int priority;
    uint64_t seq;
    WorkItem *item;
  };
  struct Timer {
    hrt_abstime deadline;
    uint64_t seq;
    hrt_abstime interval;
    WorkItem *item;
  };
  WorkItem *pop_ready();

  std::mutex mutex_;
  std::vector<Ready> ready_;
  std::vector<Timer> timers_;
  uint64_t seq_{0};
  uint64_t runs_{0};
};

// One thread per work queue configuration (created on first use) plus one timer thread.
class ThreadedExecutor final : public Executor {
 public:
  ThreadedExecutor();
  ~ThreadedExecutor() override;

  void schedule_now(WorkItem *item) override;
  void schedule_timer(WorkItem *item, hrt_abstime first_deadline, hrt_abstime interval) override;
  void cancel(WorkItem *item) override;
  void remove(WorkItem *item) override;
  void print_status(std::ostream &out) override;
  bool is_lockstep() const override { return false; }

 private:
  struct Queue;
  struct TimerThread;
  Queue &queue_for(const wq_config_t &config);

  std::mutex queues_mutex_;
  std::vector<std::unique_ptr<Queue>> queues_;
  std::unique_ptr<TimerThread> timer_;
};

}  // namespace platform
