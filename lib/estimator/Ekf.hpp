#pragma once
// Error-state EKF (15 states: δp, δv, δθ world frame, δb_gyro, δb_accel) for IMU + delayed
// external vision (position, attitude, optional velocity), with a delayed fusion horizon and an
// IMU-replay output predictor. Pure library: plain inputs and outputs, no bus, no allocation.
//
// Delay handling: IMU samples go into a ring buffer. The filter itself runs `horizon` behind
// the newest IMU sample (the "fusion horizon"), so every vision sample whose timestamp_sample is
// younger than the horizon latency is fused exactly at the IMU sample where it was observed.
// The output (what the vehicle flies on) is the horizon state integrated forward through the
// buffered IMU samples: incrementally on every sample, and replayed from the horizon after each
// fusion or reset. Limits: vision older than the horizon is dropped (counted); the output steps
// by the fused correction (no smoothing); the covariance is propagated in batches of `pred_dt`
// with the batch's mean rotation (first order); no covariance reset Jacobian after injection.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>

namespace omnindt::estimator {

using Vector3d = Eigen::Vector3d;
using Matrix3d = Eigen::Matrix3d;
using Quaterniond = Eigen::Quaterniond;
constexpr int kStates = 15;
using StateVector = Eigen::Matrix<double, kStates, 1>;
using Covariance = Eigen::Matrix<double, kStates, kStates>;

// Error-state layout.
enum StateIndex : int { kPos = 0, kVel = 3, kAtt = 6, kGyroBias = 9, kAccelBias = 12 };

// F P Fᵀ for the error-state transition over an interval dt with the accumulated velocity
// increment dv (body -> world rotated, m/s) and ∫R dt (rdt): F is the identity plus six 3x3
// blocks, so the product is done by blocks (a third of the dense product's work).
Covariance transitionCovariance(const Covariance &P, double dt, const Vector3d &dv, const Matrix3d &rdt);

constexpr double kGravity = 9.80665;

struct EkfParams {
  // Process noise (continuous densities).
  double gyro_noise{1.0e-3};        ///< rad/s/√Hz
  double accel_noise{2.0e-2};       ///< m/s²/√Hz
  double gyro_bias_noise{1.0e-4};   ///< rad/s²/√Hz (bias random walk)
  double accel_bias_noise{3.0e-3};  ///< m/s³/√Hz
  // Vision measurement noise floors (the feed's own variances are used when larger).
  double ev_pos_noise{0.01};  ///< m
  double ev_att_noise{0.01};  ///< rad
  double ev_vel_noise{0.05};  ///< m/s
  bool fuse_ev_pos{true};
  bool fuse_ev_att{true};
  bool fuse_ev_vel{true};
  // Innovation gates in standard deviations.
  double ev_pos_gate{5.0};
  double ev_att_gate{5.0};
  double ev_vel_gate{5.0};
  // Timing.
  std::uint32_t horizon_us{60000};  ///< fusion horizon behind the newest IMU sample (≥ max latency)
  std::uint32_t pred_dt_us{5000};   ///< covariance propagation batch
  std::uint32_t ev_lost_us{150000};    ///< vision_lost when no sample fused for this long (sample time)
  std::uint32_t noaid_us{1000000};     ///< position/velocity invalid after this long without fusion
  std::uint32_t reject_reset_us{500000};  ///< continuous rejection this long → reset to vision
  // Initial uncertainty (1 σ).
  double init_pos_sd{1.0};
  double init_vel_sd{0.5};
  double init_tilt_sd{0.1};
  double init_yaw_sd{0.6};
  double init_gyro_bias_sd{0.02};
  double init_accel_bias_sd{0.2};
};

struct ImuSample {
  std::uint64_t time_us{0};
  Vector3d gyro{Vector3d::Zero()};   ///< rad/s, body FRD
  Vector3d accel{Vector3d::Zero()};  ///< specific force m/s², body FRD ((0,0,-g) at rest)
  double dt{0.0};                    ///< s, since the previous sample
};

/// External vision in NED. A group is used when its flag is set; variances ≤ 0 mean "unknown".
struct VisionSample {
  std::uint64_t time_us{0};  ///< when the pose was observed (timestamp_sample)
  bool has_pos{false};
  bool has_att{false};
  bool has_vel{false};
  Vector3d pos{Vector3d::Zero()};
  Quaterniond q{Quaterniond::Identity()};  ///< body FRD → NED
  Vector3d vel{Vector3d::Zero()};
  Vector3d pos_var{Vector3d::Zero()};
  Vector3d att_var{Vector3d::Zero()};
  Vector3d vel_var{Vector3d::Zero()};
  std::uint8_t reset_counter{0};
};

struct NominalState {
  Vector3d pos{Vector3d::Zero()};
  Vector3d vel{Vector3d::Zero()};
  Quaterniond q{Quaterniond::Identity()};
  Vector3d gyro_bias{Vector3d::Zero()};
  Vector3d accel_bias{Vector3d::Zero()};
};

/// The estimate at the newest IMU sample.
struct EkfOutput {
  std::uint64_t time_us{0};
  NominalState state{};
  Vector3d angular_velocity{Vector3d::Zero()};  ///< bias-corrected, body FRD
  Vector3d acceleration{Vector3d::Zero()};      ///< NED kinematic acceleration
  Vector3d pos_var{Vector3d::Zero()};           ///< from the horizon covariance
  Vector3d vel_var{Vector3d::Zero()};
  Vector3d att_var{Vector3d::Zero()};
  bool attitude_valid{false};
  bool pos_valid{false};
  bool vel_valid{false};
  bool dead_reckoning{true};
};

struct EkfStatus {
  std::uint64_t horizon_time_us{0};
  Vector3d pos_innov{Vector3d::Zero()}, pos_innov_var{Vector3d::Zero()};
  Vector3d att_innov{Vector3d::Zero()}, att_innov_var{Vector3d::Zero()};
  Vector3d vel_innov{Vector3d::Zero()}, vel_innov_var{Vector3d::Zero()};
  double pos_test_ratio{0.0}, att_test_ratio{0.0}, vel_test_ratio{0.0};  ///< largest axis; > 1 rejected
  std::uint64_t last_fused_sample_us{0};  ///< timestamp_sample of the last fused vision sample
  std::uint64_t last_ev_delay_us{0};      ///< arrival latency of the last accepted vision sample
  bool aligned{false};       ///< position and heading taken from vision at least once
  bool vision_lost{true};
  std::uint32_t ev_fused{0};
  std::uint32_t ev_pos_rejected{0}, ev_att_rejected{0}, ev_vel_rejected{0};
  std::uint32_t ev_too_old{0};     ///< older than the horizon, or out of order
  std::uint32_t ev_nonfinite{0};   ///< samples with non-finite or malformed values (groups skipped)
  std::uint32_t ev_queue_overflow{0};
  std::uint32_t imu_rejected{0};   ///< non-finite values or bad dt
  std::uint8_t pos_reset_counter{0};
  std::uint8_t quat_reset_counter{0};
  std::uint8_t ev_reset_counter{0};    ///< the feed's counter last seen
  std::uint32_t numerical_resets{0};   ///< filter restarted after a non-finite internal value
  Vector3d pos_reset_delta{Vector3d::Zero()};                 ///< output change at the last reset
  Quaterniond quat_reset_delta{Quaterniond::Identity()};
};

/// Rotation vector ↔ quaternion (guarded near zero).
Quaterniond quatFromRotationVector(const Vector3d &v);
Vector3d rotationVectorFromQuat(const Quaterniond &q);

class Ekf {
 public:
  explicit Ekf(const EkfParams &params = {});

  /// Noise, gates, timeouts and the horizon apply at once (a shorter horizon catches up on the
  /// next IMU sample; a longer one waits).
  void setParams(const EkfParams &params);
  const EkfParams &params() const { return params_; }

  /// Starts the filter at `time_us` with a given state (tilt, heading, position as provided);
  /// the first vision sample is then fused, not used to align. Without this call the filter
  /// starts on the first IMU sample: tilt from the accelerometer, heading and position from the
  /// first vision sample.
  void initialize(const NominalState &state, std::uint64_t time_us);
  void restart();

  /// One IMU sample: buffers it, advances the output and the fusion horizon. Returns false if
  /// rejected (non-finite, dt outside (0, 0.1] s, time not increasing), which is counted.
  bool predict(const ImuSample &imu);

  /// Queues a vision sample for fusion at its sample time. `now_us` is its arrival time (for the
  /// latency figure; 0 = newest IMU time). Returns false if dropped (counted in the status).
  bool addVision(const VisionSample &ev, std::uint64_t now_us = 0);

  const EkfOutput &output() const { return out_; }
  const EkfStatus &status() const { return status_; }
  const NominalState &horizonState() const { return x_; }
  const Covariance &covariance() const { return P_; }
  bool initialized() const { return initialized_; }

 private:
  static constexpr int kImuCapacity = 512;  // ≥ horizon at the IMU rate (512 ms at 1 kHz)
  static constexpr int kEvCapacity = 16;

  void startFromAccel(const ImuSample &imu);
  void resetCovariance();
  void advanceHorizon();
  void consumeOldest();
  void propagateCovariance();
  void fuseDue(std::uint64_t t_us);
  void fuse(const VisionSample &ev);
  void resetToVision(const VisionSample &ev, bool pos, bool att);
  void replayOutput();
  void updateFlags();
  const ImuSample &imuAt(int i) const { return imu_[static_cast<std::size_t>((imu_head_ + i) % kImuCapacity)]; }

  EkfParams params_;
  bool initialized_{false};
  bool need_replay_{false};
  bool pending_pos_reset_{false};
  bool pending_att_reset_{false};

  // Fusion horizon.
  NominalState x_{};
  Covariance P_{Covariance::Zero()};
  std::uint64_t horizon_us_{0};
  // Covariance batch accumulators (world-frame spec-force delta, Σ R dt, Σ dt).
  Vector3d acc_dv_{Vector3d::Zero()};
  Matrix3d acc_rdt_{Matrix3d::Zero()};
  double acc_dt_{0.0};

  // IMU ring: [imu_head_, imu_head_ + imu_count_) not yet consumed by the horizon.
  std::array<ImuSample, kImuCapacity> imu_{};
  int imu_head_{0};
  int imu_count_{0};
  ImuSample last_imu_{};

  // Vision queue in sample-time order.
  std::array<VisionSample, kEvCapacity> ev_{};
  int ev_head_{0};
  int ev_count_{0};
  std::uint64_t last_ev_queued_us_{0};
  bool have_ev_counter_{false};

  // Continuous-rejection timers (sample time of the first rejection, 0 = none).
  std::uint64_t pos_reject_since_{0};
  std::uint64_t att_reject_since_{0};
  std::uint64_t last_pos_fused_us_{0};
  std::uint64_t last_vel_fused_us_{0};

  NominalState y_{};  // output predictor state
  EkfOutput out_{};
  EkfStatus status_{};
};

}  // namespace omnindt::estimator
