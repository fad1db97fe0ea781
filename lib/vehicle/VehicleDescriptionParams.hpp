#pragma once
// The VEH_* parameters as a member of any module (registered with the module's ModuleParams, so
// updateParams() refreshes them): `values()` for the raw numbers, `describe()` for the checked
// description. Header-only.

#include "parameters/param.hpp"
#include "vehicle/VehicleDescription.hpp"

namespace omnindt::vehicle {

class VehicleDescriptionParams {
 public:
  explicit VehicleDescriptionParams(ModuleParams *owner)
      : param_frame_{owner}, param_arm_len_{owner}, param_coax_dz_{owner}, param_coax_eff_{owner}, param_kf_{owner},
        param_km_{owner}, param_wmax_{owner}, param_tmin_{owner}, param_tau_up_{owner}, param_tau_dn_{owner},
        param_mot_map_{owner}, param_srv_min_{owner}, param_srv_max_{owner}, param_srv_rate_{owner},
        param_mass_{owner}, param_ixx_{owner}, param_iyy_{owner}, param_izz_{owner}, param_fmax_xy_{owner},
        param_fmax_z_{owner}, param_mmax_xy_{owner}, param_mmax_z_{owner}, param_arm_x_{owner}, param_arm_y_{owner},
        param_arm_z_{owner}, param_arm_roll_{owner}, param_arm_pitch_{owner}, param_arm_yaw_{owner},
        param_bat_mass_{owner}, param_bat_x0_{owner}, param_bat_z_{owner}, param_bat_xmin_{owner},
        param_bat_xmax_{owner}, param_bat_rate_{owner} {}

  DescriptionValues values() const {
    auto d = [](float f) { return static_cast<double>(f); };
    DescriptionValues v;
    v.frame = param_frame_.get();
    v.arm_length_m = d(param_arm_len_.get());
    v.coax_half_gap_m = d(param_coax_dz_.get());
    v.lower_rotor_efficiency = d(param_coax_eff_.get());
    v.thrust_coefficient = d(param_kf_.get());
    v.moment_ratio_m = d(param_km_.get());
    v.max_rotor_speed_rad_s = d(param_wmax_.get());
    v.min_thrust_n = d(param_tmin_.get());
    v.motor_tau_up_s = d(param_tau_up_.get());
    v.motor_tau_down_s = d(param_tau_dn_.get());
    v.motor_mapping = param_mot_map_.get();
    v.servo_min_rad = d(param_srv_min_.get());
    v.servo_max_rad = d(param_srv_max_.get());
    v.servo_rate_rad_s = d(param_srv_rate_.get());
    v.mass_kg = d(param_mass_.get());
    v.inertia_kg_m2 = Eigen::Vector3d(d(param_ixx_.get()), d(param_iyy_.get()), d(param_izz_.get()));
    v.max_force_n = Eigen::Vector3d(d(param_fmax_xy_.get()), d(param_fmax_xy_.get()), d(param_fmax_z_.get()));
    v.max_torque_nm = Eigen::Vector3d(d(param_mmax_xy_.get()), d(param_mmax_xy_.get()), d(param_mmax_z_.get()));
    v.arm_mount_m = Eigen::Vector3d(d(param_arm_x_.get()), d(param_arm_y_.get()), d(param_arm_z_.get()));
    v.arm_mount_rpy_rad = Eigen::Vector3d(d(param_arm_roll_.get()), d(param_arm_pitch_.get()), d(param_arm_yaw_.get()));
    v.battery_mass_kg = d(param_bat_mass_.get());
    v.battery_x0_m = d(param_bat_x0_.get());
    v.battery_z_m = d(param_bat_z_.get());
    v.battery_x_min_m = d(param_bat_xmin_.get());
    v.battery_x_max_m = d(param_bat_xmax_.get());
    v.battery_rate_m_s = d(param_bat_rate_.get());
    return v;
  }
  Expected<VehicleDescription> describe() const { return vehicle::describe(values()); }

 private:
  ParamInt<params::VEH_FRAME> param_frame_;
  ParamFloat<params::VEH_ARM_LEN> param_arm_len_;
  ParamFloat<params::VEH_COAX_DZ> param_coax_dz_;
  ParamFloat<params::VEH_COAX_EFF> param_coax_eff_;
  ParamFloat<params::VEH_ROTOR_KF> param_kf_;
  ParamFloat<params::VEH_ROTOR_KM> param_km_;
  ParamFloat<params::VEH_ROTOR_WMAX> param_wmax_;
  ParamFloat<params::VEH_ROTOR_TMIN> param_tmin_;
  ParamFloat<params::VEH_MOT_TAU_UP> param_tau_up_;
  ParamFloat<params::VEH_MOT_TAU_DN> param_tau_dn_;
  ParamInt<params::VEH_MOT_MAP> param_mot_map_;
  ParamFloat<params::VEH_SRV_MIN> param_srv_min_;
  ParamFloat<params::VEH_SRV_MAX> param_srv_max_;
  ParamFloat<params::VEH_SRV_RATE> param_srv_rate_;
  ParamFloat<params::VEH_MASS> param_mass_;
  ParamFloat<params::VEH_IXX> param_ixx_;
  ParamFloat<params::VEH_IYY> param_iyy_;
  ParamFloat<params::VEH_IZZ> param_izz_;
  ParamFloat<params::VEH_FMAX_XY> param_fmax_xy_;
  ParamFloat<params::VEH_FMAX_Z> param_fmax_z_;
  ParamFloat<params::VEH_MMAX_XY> param_mmax_xy_;
  ParamFloat<params::VEH_MMAX_Z> param_mmax_z_;
  ParamFloat<params::VEH_ARM_X> param_arm_x_;
  ParamFloat<params::VEH_ARM_Y> param_arm_y_;
  ParamFloat<params::VEH_ARM_Z> param_arm_z_;
  ParamFloat<params::VEH_ARM_ROLL> param_arm_roll_;
  ParamFloat<params::VEH_ARM_PITCH> param_arm_pitch_;
  ParamFloat<params::VEH_ARM_YAW> param_arm_yaw_;
  ParamFloat<params::VEH_BAT_MASS> param_bat_mass_;
  ParamFloat<params::VEH_BAT_X0> param_bat_x0_;
  ParamFloat<params::VEH_BAT_Z> param_bat_z_;
  ParamFloat<params::VEH_BAT_XMIN> param_bat_xmin_;
  ParamFloat<params::VEH_BAT_XMAX> param_bat_xmax_;
  ParamFloat<params::VEH_BAT_RATE> param_bat_rate_;
};

}  // namespace omnindt::vehicle
