#pragma once
// NTP-style clock offset between a companion and the vehicle from four timestamps per exchange
// (msg/Timesync.msg): t0 companion send, t1 vehicle receive, t2 vehicle send, t3 companion
// receive. The same estimator runs on both sides (the bridge gets t3 in the companion's next
// request; ndt_monitor has all four at once).
//
//   offset = ((t0 - t1) + (t3 - t2)) / 2   companion clock minus vehicle clock
//   rtt    = (t3 - t0) - (t2 - t1)         the network's round trip, without the vehicle's queueing
//
// The error of one exchange is at most rtt/2 (asymmetric paths), so exchanges with a round trip
// above max_rtt are discarded. The estimate starts at the first exchange, averages the next ones
// (1/n) until it has `converge_samples`, then follows with a low-pass of `alpha`. A companion clock
// step shows as `jump_samples` consecutive exchanges off the estimate by more than `jump_us`: the
// estimate restarts there (one outlier is just ignored). It expires after `timeout_us` without an
// accepted exchange (a companion that stopped syncing cannot keep stamping samples).

#include <cstdint>

namespace omnindt::dds {

struct TimeSyncConfig {
  uint32_t max_rtt_us{20000};
  int converge_samples{5};
  double alpha{0.1};
  uint32_t jump_us{50000};
  int jump_samples{3};
  uint64_t timeout_us{5000000};
};

struct TimeSyncExchange {
  uint64_t t0, t1, t2, t3;
};

class TimeSyncEstimator {
 public:
  enum class Result : uint8_t { Accepted, RejectedRtt, RejectedOutlier, Restarted };

  explicit TimeSyncEstimator(const TimeSyncConfig &config = {}) : config_(config) {}
  // `now` is the clock the estimate's age is judged by (vehicle clock on the vehicle).
  Result update(const TimeSyncExchange &e, uint64_t now);
  void reset();

  bool converged(uint64_t now) const {
    return samples_ >= config_.converge_samples && now - last_accepted_ <= config_.timeout_us;
  }
  int64_t offset_us() const { return offset_; }     // companion minus vehicle
  int64_t observed_us() const { return observed_; }  // from the last exchange alone
  uint32_t rtt_us() const { return rtt_; }          // of the last exchange
  int samples() const { return samples_; }

  // companion time -> vehicle time with the current estimate.
  int64_t to_vehicle(uint64_t companion_us) const { return static_cast<int64_t>(companion_us) - offset_; }
  // vehicle time -> companion time.
  int64_t to_companion(uint64_t vehicle_us) const { return static_cast<int64_t>(vehicle_us) + offset_; }

 private:
  TimeSyncConfig config_;
  int64_t offset_{0};
  int64_t observed_{0};
  uint32_t rtt_{0};
  int samples_{0};
  int jumps_{0};
  uint64_t last_accepted_{0};
};

}  // namespace omnindt::dds
