#pragma once
// tilt_allocator: vehicle_thrust_setpoint + vehicle_torque_setpoint -> actuator_motors,
// actuator_servos and tilt_allocator_status. Runs on callbacks of both and allocates once per
// consistent pair: a thrust and a torque setpoint with the same timestamp_sample (the estimate
// both were computed from), whichever was published first.
// The law lives in lib/allocation; the geometry, limits, motor map and normalisation come from
// the vehicle description (VEH_*, lib/vehicle). This module converts units, rebuilds the
// allocator when parameters or the failed-rotor set change, and rejects non-finite setpoints
// (counted and flagged; the last valid outputs are published again).
// Servo health (lib/allocation/ServoHealthMonitor): the commanded unit angles against the
// measured ones (actuator_servos_status, TA_SRV_*). A unit that does not follow is held at its
// measured angle from then on (a fixed-direction thrust source); failures are published in
// failure_detector_status.servo_failure_mask (keeping the rotor bits) and tilt_allocator_status.

#include <ostream>
#include <string>

#include "allocation/ServoHealthMonitor.hpp"
#include "allocation/TiltRotorAllocator.hpp"
#include "allocation/WrenchNormalisation.hpp"
#include "parameters/param.hpp"
#include "util/Expected.hpp"
#include "platform/module.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/SubscriptionCallback.hpp"
#include "uorb/topics/actuator_motors.hpp"
#include "uorb/topics/actuator_servos.hpp"
#include "uorb/topics/actuator_servos_status.hpp"
#include "uorb/topics/failure_detector_status.hpp"
#include "uorb/topics/parameter_update.hpp"
#include "uorb/topics/tilt_allocator_status.hpp"
#include "uorb/topics/vehicle_thrust_setpoint.hpp"
#include "uorb/topics/vehicle_torque_setpoint.hpp"
#include "vehicle/VehicleDescriptionParams.hpp"

namespace omnindt {

using namespace time_literals;

class TiltAllocator final : public platform::ModuleBase, public platform::ScheduledWorkItem, public ModuleParams {
 public:
  TiltAllocator();
  ~TiltAllocator() override;

  static std::unique_ptr<TiltAllocator> create(platform::Shell &shell, const platform::Args &args, std::string &error);
  Status init();
  platform::WorkItem *work_item() override { return this; }
  void print_status(std::ostream &out) const override;

  const allocation::TiltRotorAllocator &allocator() const { return allocator_; }
  const allocation::ServoHealthMonitor &servoMonitor() const { return monitor_; }
  uint32_t rejectedCount() const { return rejected_; }
  // Runs that had one half of a pair only (waiting for the other half).
  uint32_t unpairedCount() const { return unpaired_; }

 private:
  void Run() override;
  void updateParams() override;
  // Refused (the previous configuration, if any, stays in use) with the reason, also kept in config_error_.
  Status reconfigure();
  void publish(hrt_abstime timestamp_sample);
  // Both setpoints received, from the same sample, newer than the last pair allocated.
  bool isNewPair(const vehicle_thrust_setpoint_s &thrust, const vehicle_torque_setpoint_s &torque) const;
  // Feedback in, the health verdict out: holds newly stuck units, publishes a changed mask.
  void monitorServos(hrt_abstime now);
  Status configureMonitor();

  allocation::TiltRotorAllocator allocator_;
  allocation::AllocatorState state_{};
  allocation::AllocatorOutput output_{};
  allocation::WrenchScale scale_{};
  allocation::RotorMask failed_rotors_{0};
  allocation::ServoHealthMonitor monitor_;
  uint16_t published_servo_mask_{0};
  bool have_output_{false};
  bool last_rejected_{false};
  uint32_t rejected_{0};
  std::string config_error_;
  allocation::Vector6d wrench_sp_{allocation::Vector6d::Zero()};
  hrt_abstime last_sample_{0};
  bool have_pair_{false};
  hrt_abstime last_pair_sample_{0};
  uint32_t unpaired_{0};
  float compute_time_us_{0.f};

  uORB::SubscriptionCallbackWorkItem thrust_sub_{this, ORB_ID(vehicle_thrust_setpoint)};
  uORB::SubscriptionCallbackWorkItem torque_sub_{this, ORB_ID(vehicle_torque_setpoint)};
  uORB::Subscription failure_sub_{ORB_ID(failure_detector_status)};
  uORB::Subscription servo_feedback_sub_{ORB_ID(actuator_servos_status)};
  uORB::Publication<failure_detector_status_s> failure_pub_{ORB_ID(failure_detector_status)};
  failure_detector_status_s failure_{};  // the last one received (the rotor detector's bits)
  uORB::SubscriptionInterval parameter_update_sub_{ORB_ID(parameter_update), 100_ms};
  uORB::Publication<actuator_motors_s> motors_pub_{ORB_ID(actuator_motors)};
  uORB::Publication<actuator_servos_s> servos_pub_{ORB_ID(actuator_servos)};
  uORB::Publication<tilt_allocator_status_s> status_pub_{ORB_ID(tilt_allocator_status)};
  vehicle_thrust_setpoint_s thrust_sp_{};
  vehicle_torque_setpoint_s torque_sp_{};

  platform::PerfCounter rejected_perf_{platform::PerfCounter::Type::Count, "tilt_allocator: rejected setpoints"};

  vehicle::VehicleDescriptionParams description_{this};
  ParamBool<params::TA_NS_TILT> param_ns_tilt_{this};
  ParamFloat<params::TA_TRQ_PRIO> param_trq_prio_{this};
  ParamFloat<params::TA_SRV_ERR_MAX> param_srv_err_max_{this};
  ParamFloat<params::TA_SRV_ERR_T> param_srv_err_t_{this};
  ParamFloat<params::TA_SRV_FB_TMO> param_srv_fb_tmo_{this};
  ParamFloat<params::TA_SRV_TAU> param_srv_tau_{this};
};

}  // namespace omnindt
