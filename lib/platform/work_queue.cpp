#include "platform/work_queue.hpp"

#include <pthread.h>

#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <limits>
#include <ostream>
#include <thread>

namespace platform {

// ---------------------------------------------------------------------------------------------
// WorkItem

WorkItem::WorkItem(const char *name, const wq_config_t &config)
    : name_(name),
      config_(config),
      run_perf_(PerfCounter::Type::Elapsed, std::string(name) + ": cycle"),
      interval_perf_(PerfCounter::Type::Interval, std::string(name) + ": interval") {}

WorkItem::~WorkItem() { Deinit(); }

void WorkItem::Deinit() {
  stopped_.store(true, std::memory_order_release);
  executor().remove(this);
}

void WorkItem::ScheduleNow() {
  if (!stopped_.load(std::memory_order_acquire)) {
    executor().schedule_now(this);
  }
}

void WorkItem::ScheduleDelayed(hrt_abstime delay_us) {
  if (!stopped_.load(std::memory_order_acquire)) {
    executor().schedule_timer(this, hrt_absolute_time() + delay_us, 0);
  }
}

void WorkItem::ScheduleOnInterval(hrt_abstime interval_us, hrt_abstime delay_us) {
  if (!stopped_.load(std::memory_order_acquire)) {
    executor().schedule_timer(this, hrt_absolute_time() + (delay_us ? delay_us : interval_us), interval_us);
  }
}

void WorkItem::ScheduleClear() { executor().cancel(this); }

void WorkItem::run_from_executor() {
  running_.store(true, std::memory_order_release);
  // Clear the queued flag before Run(): a publication during Run() schedules the item again.
  queued_.store(false, std::memory_order_release);
  interval_perf_.tick();
  run_perf_.begin();
  Run();
  run_perf_.end();
  running_.store(false, std::memory_order_release);
}

// ---------------------------------------------------------------------------------------------
// Process-wide executor

namespace {
std::atomic<Executor *> g_executor{nullptr};
std::mutex g_default_mutex;
std::unique_ptr<ThreadedExecutor> g_default;
}  // namespace

Executor &executor() {
  Executor *e = g_executor.load(std::memory_order_acquire);
  if (e != nullptr) {
    return *e;
  }
  std::lock_guard lock(g_default_mutex);
  if (!g_default) {
    g_default = std::make_unique<ThreadedExecutor>();
  }
  Executor *expected = nullptr;
  g_executor.compare_exchange_strong(expected, g_default.get());
  return *g_executor.load();
}

void set_executor(Executor *e) { g_executor.store(e, std::memory_order_release); }

// ---------------------------------------------------------------------------------------------
// LockstepExecutor

LockstepExecutor::LockstepExecutor(hrt_abstime start_us) {
  clock_use_lockstep(start_us);
  ready_.reserve(64);
  timers_.reserve(64);
}

LockstepExecutor::~LockstepExecutor() = default;

void LockstepExecutor::schedule_now(WorkItem *item) {
  if (!claim(item)) {
    return;
  }
  std::lock_guard lock(mutex_);
  ready_.push_back({item->config().priority, seq_++, item});
}

void LockstepExecutor::schedule_timer(WorkItem *item, hrt_abstime first_deadline, hrt_abstime interval) {
  std::lock_guard lock(mutex_);
  std::erase_if(timers_, [item](const Timer &t) { return t.item == item; });
  timers_.push_back({first_deadline, seq_++, interval, item});
}

void LockstepExecutor::cancel(WorkItem *item) {
  std::lock_guard lock(mutex_);
  std::erase_if(timers_, [item](const Timer &t) { return t.item == item; });
  const auto removed = std::erase_if(ready_, [item](const Ready &r) { return r.item == item; });
  if (removed) {
    unclaim(item);
  }
}

void LockstepExecutor::remove(WorkItem *item) { cancel(item); }

WorkItem *LockstepExecutor::pop_ready() {
  std::lock_guard lock(mutex_);
  if (ready_.empty()) {
    return nullptr;
  }
  // Highest priority first, then first scheduled first: a total order, so runs are repeatable.
  auto best = std::min_element(ready_.begin(), ready_.end(), [](const Ready &a, const Ready &b) {
    return a.priority != b.priority ? a.priority > b.priority : a.seq < b.seq;
  });
  WorkItem *item = best->item;
  ready_.erase(best);
  return item;
}

uint64_t LockstepExecutor::run_ready() {
  uint64_t runs = 0;
  while (WorkItem *item = pop_ready()) {
    run_item(item);
    ++runs;
  }
  runs_ += runs;
  return runs;
}

hrt_abstime LockstepExecutor::next_deadline() {
  std::lock_guard lock(mutex_);
  hrt_abstime next = std::numeric_limits<hrt_abstime>::max();
  for (const Timer &t : timers_) {
    next = std::min(next, t.deadline);
  }
  return next;
}

uint64_t LockstepExecutor::run_until(hrt_abstime t_end) {
  uint64_t runs = run_ready();
  for (;;) {
    const hrt_abstime deadline = next_deadline();
    if (deadline > t_end) {
      break;
    }
    clock_set_lockstep_time(std::max(deadline, hrt_absolute_time()));
    {
      // Fire every timer due now, in (deadline, seq) order.
      std::lock_guard lock(mutex_);
      std::sort(timers_.begin(), timers_.end(), [](const Timer &a, const Timer &b) {
        return a.deadline != b.deadline ? a.deadline < b.deadline : a.seq < b.seq;
      });
      const hrt_abstime now = hrt_absolute_time();
      for (auto it = timers_.begin(); it != timers_.end();) {
        if (it->deadline > now) {
          break;
        }
        WorkItem *item = it->item;
        if (claim(item)) {
          ready_.push_back({item->config().priority, seq_++, item});
        }
        if (it->interval > 0) {
          it->deadline += it->interval;
          if (it->deadline <= now) {
            it->deadline = now + it->interval;  // fell behind: skip, never burst
          }
          it->seq = seq_++;
          ++it;
        } else {
          it = timers_.erase(it);
        }
      }
    }
    runs += run_ready();
  }
  clock_set_lockstep_time(std::max(t_end, hrt_absolute_time()));
  return runs;
}

void LockstepExecutor::print_status(std::ostream &out) {
  std::lock_guard lock(mutex_);
  char line[160];
  std::snprintf(line, sizeof(line), "lockstep executor: t = %.6f s, %llu runs, %zu timers, %zu ready\n",
                static_cast<double>(hrt_absolute_time()) * 1e-6, static_cast<unsigned long long>(runs_),
                timers_.size(), ready_.size());
  out << line;
  std::vector<Timer> timers = timers_;
  std::sort(timers.begin(), timers.end(), [](const Timer &a, const Timer &b) {
    return a.item->config().priority != b.item->config().priority
               ? a.item->config().priority > b.item->config().priority
               : std::string(a.item->ItemName()) < b.item->ItemName();
  });
  for (const Timer &t : timers) {
    std::snprintf(line, sizeof(line), "  %-22s %-24s every %8.3f ms, %10llu runs, %8.2f us avg\n",
                  t.item->config().name, t.item->ItemName(), static_cast<double>(t.interval) * 1e-3,
                  static_cast<unsigned long long>(t.item->run_count()), t.item->run_perf().mean_us());
    out << line;
  }
}

// ---------------------------------------------------------------------------------------------
// ThreadedExecutor

struct ThreadedExecutor::Queue {
  explicit Queue(const wq_config_t &c) : config(c) {
    thread = std::thread([this] { loop(); });
    pthread_setname_np(thread.native_handle(), std::string(config.name).substr(0, 15).c_str());
  }
  ~Queue() {
    {
      std::lock_guard lock(mutex);
      exit = true;
    }
    wake.notify_one();
    thread.join();
  }
  void push(WorkItem *item) {
    {
      std::lock_guard lock(mutex);
      items.push_back(item);
    }
    wake.notify_one();
  }
  void erase(WorkItem *item) {
    std::lock_guard lock(mutex);
    std::erase(items, item);
  }
  void loop() {
    for (;;) {
      WorkItem *item = nullptr;
      {
        std::unique_lock lock(mutex);
        wake.wait(lock, [this] { return exit || !items.empty(); });
        if (exit) {
          return;
        }
        item = items.front();
        items.pop_front();
        current = item;
      }
      run_item(item);
      {
        std::lock_guard lock(mutex);
        current = nullptr;
      }
    }
  }

  const wq_config_t &config;
  std::mutex mutex;
  std::deque<WorkItem *> items;
  WorkItem *current{nullptr};
  bool exit{false};
  std::condition_variable wake;
  std::thread thread;
};

struct ThreadedExecutor::TimerThread {
  struct Timer {
    hrt_abstime deadline;
    hrt_abstime interval;
    WorkItem *item;
  };
  explicit TimerThread(ThreadedExecutor &owner) : executor(owner) {
    thread = std::thread([this] { loop(); });
    pthread_setname_np(thread.native_handle(), "wq:timer");
  }
  ~TimerThread() {
    {
      std::lock_guard lock(mutex);
      exit = true;
    }
    cv.notify_all();
    thread.join();
  }
  void loop() {
    std::unique_lock lock(mutex);
    while (!exit) {
      hrt_abstime next = std::numeric_limits<hrt_abstime>::max();
      for (const Timer &t : timers) {
        next = std::min(next, t.deadline);
      }
      const hrt_abstime now = hrt_absolute_time();
      if (next > now) {
        if (next == std::numeric_limits<hrt_abstime>::max()) {
          cv.wait(lock);
        } else {
          cv.wait_for(lock, std::chrono::microseconds(next - now));
        }
        continue;
      }
      for (auto it = timers.begin(); it != timers.end();) {
        if (it->deadline > now) {
          ++it;
          continue;
        }
        executor.schedule_now(it->item);
        if (it->interval > 0) {
          it->deadline += it->interval;
          if (it->deadline <= now) {
            it->deadline = now + it->interval;
          }
          ++it;
        } else {
          it = timers.erase(it);
        }
      }
    }
  }

  ThreadedExecutor &executor;
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<Timer> timers;
  bool exit{false};
  std::thread thread;
};

ThreadedExecutor::ThreadedExecutor() : timer_(std::make_unique<TimerThread>(*this)) {}

ThreadedExecutor::~ThreadedExecutor() {
  timer_.reset();
  queues_.clear();
}

ThreadedExecutor::Queue &ThreadedExecutor::queue_for(const wq_config_t &config) {
  std::lock_guard lock(queues_mutex_);
  for (auto &q : queues_) {
    if (&q->config == &config || std::string(q->config.name) == config.name) {
      return *q;
    }
  }
  queues_.push_back(std::make_unique<Queue>(config));
  return *queues_.back();
}

void ThreadedExecutor::schedule_now(WorkItem *item) {
  if (!claim(item)) {
    return;
  }
  void *cached = item->queue_cache_.load(std::memory_order_acquire);
  if (cached == nullptr) {
    cached = &queue_for(item->config());
    item->queue_cache_.store(cached, std::memory_order_release);
  }
  static_cast<Queue *>(cached)->push(item);
}

void ThreadedExecutor::schedule_timer(WorkItem *item, hrt_abstime first_deadline, hrt_abstime interval) {
  {
    std::lock_guard lock(timer_->mutex);
    std::erase_if(timer_->timers, [item](const TimerThread::Timer &t) { return t.item == item; });
    timer_->timers.push_back({first_deadline, interval, item});
  }
  timer_->cv.notify_all();
}

void ThreadedExecutor::cancel(WorkItem *item) {
  {
    std::lock_guard lock(timer_->mutex);
    std::erase_if(timer_->timers, [item](const TimerThread::Timer &t) { return t.item == item; });
  }
  if (void *cached = item->queue_cache_.load(std::memory_order_acquire)) {
    static_cast<Queue *>(cached)->erase(item);
  }
  unclaim(item);
}

void ThreadedExecutor::remove(WorkItem *item) {
  cancel(item);
  auto *queue = static_cast<Queue *>(item->queue_cache_.load(std::memory_order_acquire));
  if (queue == nullptr || queue->thread.get_id() == std::this_thread::get_id()) {
    return;  // never ran, or removing itself from its own Run()
  }
  while (item->running_.load(std::memory_order_acquire)) {
    std::this_thread::yield();
  }
  queue->erase(item);  // a publication may have queued it again while it ran
}

void ThreadedExecutor::print_status(std::ostream &out) {
  std::lock_guard lock(queues_mutex_);
  std::vector<Queue *> sorted;
  for (auto &q : queues_) {
    sorted.push_back(q.get());
  }
  std::sort(sorted.begin(), sorted.end(), [](Queue *a, Queue *b) { return a->config.priority > b->config.priority; });
  char line[160];
  for (Queue *q : sorted) {
    std::lock_guard qlock(q->mutex);
    std::snprintf(line, sizeof(line), "%-22s priority %3d, %zu queued\n", q->config.name, q->config.priority,
                  q->items.size());
    out << line;
  }
  std::lock_guard tlock(timer_->mutex);
  for (const auto &t : timer_->timers) {
    std::snprintf(line, sizeof(line), "  timer %-24s every %8.3f ms, %10llu runs, %8.2f us avg\n", t.item->ItemName(),
                  static_cast<double>(t.interval) * 1e-3, static_cast<unsigned long long>(t.item->run_count()),
                  t.item->run_perf().mean_us());
    out << line;
  }
}

}  // namespace platform
