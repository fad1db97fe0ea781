#include "dds/TimeSync.hpp"

#include <cstdlib>

namespace omnindt::dds {

void TimeSyncEstimator::reset() {
  offset_ = 0;
  samples_ = 0;
  jumps_ = 0;
  last_accepted_ = 0;
}

TimeSyncEstimator::Result TimeSyncEstimator::update(const TimeSyncExchange &e, uint64_t now) {
  const int64_t t0 = static_cast<int64_t>(e.t0), t1 = static_cast<int64_t>(e.t1);
  const int64_t t2 = static_cast<int64_t>(e.t2), t3 = static_cast<int64_t>(e.t3);
  const int64_t rtt = (t3 - t0) - (t2 - t1);
  if (rtt < 0 || rtt > static_cast<int64_t>(config_.max_rtt_us) || t2 < t1 || t3 < t0) return Result::RejectedRtt;
  observed_ = ((t0 - t1) + (t3 - t2)) / 2;
  rtt_ = static_cast<uint32_t>(rtt);
  if (samples_ > 0 && std::llabs(observed_ - offset_) > static_cast<long long>(config_.jump_us)) {
    if (++jumps_ < config_.jump_samples) return Result::RejectedOutlier;
    reset();
    offset_ = observed_;
    samples_ = 1;
    last_accepted_ = now;
    return Result::Restarted;
  }
  jumps_ = 0;
  if (samples_ == 0) {
    offset_ = observed_;
  } else {
    const double gain = samples_ < config_.converge_samples ? 1.0 / (samples_ + 1) : config_.alpha;
    offset_ += static_cast<int64_t>(gain * static_cast<double>(observed_ - offset_));
  }
  ++samples_;
  last_accepted_ = now;
  return Result::Accepted;
}

}  // namespace omnindt::dds
