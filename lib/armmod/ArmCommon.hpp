#pragma once
// Helpers shared by the arm modules (arm_controller, ft_sensor, battery_balancer, arm_sim,
// ndt_mission): the URDF location, the arm's mounting pose on the body (VEH_ARM_*) and home
// joint angles (ARM_HOME_Q*), gravity in the arm frames and float/double conversions.
// Header-only, no state beyond the parameter handles.

#include <cmath>
#include <string>

#include <Eigen/Geometry>

#include "arm/ArmModel.hpp"
#include "parameters/param.hpp"
#include "platform/romfs.hpp"
#include "platform/shell.hpp"
#include "util/Expected.hpp"
#include "vehicle/VehicleDescription.hpp"

namespace omnindt::armmod {

inline constexpr double kGravity = 9.80665;
inline constexpr const char *kDefaultUrdf = "urdf/ndt_arm.urdf";  // under the ROMFS root

// `<module> start [-u <urdf>]`: the URDF path (default: ROMFS/urdf/ndt_arm.urdf of the image).
inline Expected<std::string> urdfPathFromArgs(const platform::Args &args) {
  std::string path = platform::romfs_path(kDefaultUrdf);
  for (size_t i = 2; i < args.size(); ++i) {
    if (args[i] == "-u" && i + 1 < args.size()) {
      path = args[++i];
    } else {
      return Expected<std::string>::failure("unknown option '" + args[i] + "' (usage: start [-u <urdf>])");
    }
  }
  return path;
}

// The arm's mounting pose on the body (VEH_ARM_*, part of the vehicle description) and its home
// joint angles (ARM_HOME_Q*), read by every arm module from the same parameters. A member of the
// module, registered with the module's ModuleParams so that updateParams() refreshes it.
class ArmGeometryParams {
 public:
  explicit ArmGeometryParams(ModuleParams *owner)
      : param_x_{owner}, param_y_{owner}, param_z_{owner}, param_roll_{owner}, param_pitch_{owner}, param_yaw_{owner},
        param_q0_{owner}, param_q1_{owner}, param_q2_{owner}, param_q3_{owner}, param_q4_{owner} {}
  arm::Pose mount() const {
    auto d = [](float f) { return static_cast<double>(f); };
    return vehicle::mountPose(Eigen::Vector3d(d(param_x_.get()), d(param_y_.get()), d(param_z_.get())),
                              Eigen::Vector3d(d(param_roll_.get()), d(param_pitch_.get()), d(param_yaw_.get())));
  }
  arm::JointVector home() const {
    arm::JointVector q;
    q << param_q0_.get(), param_q1_.get(), param_q2_.get(), param_q3_.get(), param_q4_.get();
    return q;
  }

 private:
  ParamFloat<params::VEH_ARM_X> param_x_;
  ParamFloat<params::VEH_ARM_Y> param_y_;
  ParamFloat<params::VEH_ARM_Z> param_z_;
  ParamFloat<params::VEH_ARM_ROLL> param_roll_;
  ParamFloat<params::VEH_ARM_PITCH> param_pitch_;
  ParamFloat<params::VEH_ARM_YAW> param_yaw_;
  ParamFloat<params::ARM_HOME_Q0> param_q0_;
  ParamFloat<params::ARM_HOME_Q1> param_q1_;
  ParamFloat<params::ARM_HOME_Q2> param_q2_;
  ParamFloat<params::ARM_HOME_Q3> param_q3_;
  ParamFloat<params::ARM_HOME_Q4> param_q4_;
};

// Gravity acceleration in the body frame for attitude q (body -> NED).
inline Eigen::Vector3d gravityBody(const Eigen::Quaterniond &q) {
  return q.conjugate() * Eigen::Vector3d(0.0, 0.0, kGravity);
}

inline Eigen::Quaterniond quatFrom(const float q[4]) {
  return Eigen::Quaterniond(static_cast<double>(q[0]), static_cast<double>(q[1]), static_cast<double>(q[2]),
                            static_cast<double>(q[3]));
}

inline void toFloat(const Eigen::Vector3d &v, float out[3]) {
  for (int k = 0; k < 3; ++k) out[k] = static_cast<float>(v(k));
}

inline void toFloat(const Eigen::Quaterniond &q, float out[4]) {
  out[0] = static_cast<float>(q.w());
  out[1] = static_cast<float>(q.x());
  out[2] = static_cast<float>(q.y());
  out[3] = static_cast<float>(q.z());
}

inline Eigen::Vector3d vec3(const float v[3]) {
  return Eigen::Vector3d(static_cast<double>(v[0]), static_cast<double>(v[1]), static_cast<double>(v[2]));
}

}  // namespace omnindt::armmod
