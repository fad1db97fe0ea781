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
      : frame_{owner}, arm_len_{owner}, coax_dz_{owner}, coax_eff_{owner}, kf_{owner}, km_{owner}, wmax_{owner},
        tmin_{owner}, tau_up_{owner}, tau_dn_{owner}, mot_map_{owner}, srv_min_{owner}, srv_max_{owner},
        srv_rate_{owner}, mass_{owner}, ixx_{owner}, iyy_{owner}, izz_{owner}, fmax_xy_{owner}, fmax_z_{owner},
        mmax_xy_{owner}, mmax_z_{owner}, arm_x_{owner}, arm_y_{owner}, arm_z_{owner}, arm_roll_{owner},
        arm_pitch_{owner}, arm_yaw_{owner}, bat_mass_{owner}, bat_x0_{owner}, bat_z_{owner}, bat_xmin_{owner},
        bat_xmax_{owner}, bat_rate_{owner} {}

  DescriptionValues values() const {
    auto d = [](float f) { return static_cast<double>(f); };
    DescriptionValues v;
    v.frame = frame_.get();
    v.arm_length_m = d(arm_len_.get());
    v.coax_half_gap_m = d(coax_dz_.get());
    v.lower_rotor_efficiency = d(coax_eff_.get());
    v.thrust_coefficient = d(kf_.get());
    v.moment_ratio_m = d(km_.get());
    v.max_rotor_speed_rad_s = d(wmax_.get());
    v.min_thrust_n = d(tmin_.get());
    v.motor_tau_up_s = d(tau_up_.get());
    v.motor_tau_down_s = d(tau_dn_.get());
    v.motor_mapping = mot_map_.get();
    v.servo_min_rad = d(srv_min_.get());
    v.servo_max_rad = d(srv_max_.get());
    v.servo_rate_rad_s = d(srv_rate_.get());
    v.mass_kg = d(mass_.get());
    v.inertia_kg_m2 = Eigen::Vector3d(d(ixx_.get()), d(iyy_.get()), d(izz_.get()));
    v.max_force_n = Eigen::Vector3d(d(fmax_xy_.get()), d(fmax_xy_.get()), d(fmax_z_.get()));
    v.max_torque_nm = Eigen::Vector3d(d(mmax_xy_.get()), d(mmax_xy_.get()), d(mmax_z_.get()));
    v.arm_mount_m = Eigen::Vector3d(d(arm_x_.get()), d(arm_y_.get()), d(arm_z_.get()));
    v.arm_mount_rpy_rad = Eigen::Vector3d(d(arm_roll_.get()), d(arm_pitch_.get()), d(arm_yaw_.get()));
    v.battery_mass_kg = d(bat_mass_.get());
    v.battery_x0_m = d(bat_x0_.get());
    v.battery_z_m = d(bat_z_.get());
    v.battery_x_min_m = d(bat_xmin_.get());
    v.battery_x_max_m = d(bat_xmax_.get());
    v.battery_rate_m_s = d(bat_rate_.get());
    return v;
  }
  Expected<VehicleDescription> describe() const { return vehicle::describe(values()); }

 private:
  ParamInt<params::VEH_FRAME> frame_;
  ParamFloat<params::VEH_ARM_LEN> arm_len_;
  ParamFloat<params::VEH_COAX_DZ> coax_dz_;
  ParamFloat<params::VEH_COAX_EFF> coax_eff_;
  ParamFloat<params::VEH_ROTOR_KF> kf_;
  ParamFloat<params::VEH_ROTOR_KM> km_;
  ParamFloat<params::VEH_ROTOR_WMAX> wmax_;
  ParamFloat<params::VEH_ROTOR_TMIN> tmin_;
  ParamFloat<params::VEH_MOT_TAU_UP> tau_up_;
  ParamFloat<params::VEH_MOT_TAU_DN> tau_dn_;
  ParamInt<params::VEH_MOT_MAP> mot_map_;
  ParamFloat<params::VEH_SRV_MIN> srv_min_;
  ParamFloat<params::VEH_SRV_MAX> srv_max_;
  ParamFloat<params::VEH_SRV_RATE> srv_rate_;
  ParamFloat<params::VEH_MASS> mass_;
  ParamFloat<params::VEH_IXX> ixx_;
  ParamFloat<params::VEH_IYY> iyy_;
  ParamFloat<params::VEH_IZZ> izz_;
  ParamFloat<params::VEH_FMAX_XY> fmax_xy_;
  ParamFloat<params::VEH_FMAX_Z> fmax_z_;
  ParamFloat<params::VEH_MMAX_XY> mmax_xy_;
  ParamFloat<params::VEH_MMAX_Z> mmax_z_;
  ParamFloat<params::VEH_ARM_X> arm_x_;
  ParamFloat<params::VEH_ARM_Y> arm_y_;
  ParamFloat<params::VEH_ARM_Z> arm_z_;
  ParamFloat<params::VEH_ARM_ROLL> arm_roll_;
  ParamFloat<params::VEH_ARM_PITCH> arm_pitch_;
  ParamFloat<params::VEH_ARM_YAW> arm_yaw_;
  ParamFloat<params::VEH_BAT_MASS> bat_mass_;
  ParamFloat<params::VEH_BAT_X0> bat_x0_;
  ParamFloat<params::VEH_BAT_Z> bat_z_;
  ParamFloat<params::VEH_BAT_XMIN> bat_xmin_;
  ParamFloat<params::VEH_BAT_XMAX> bat_xmax_;
  ParamFloat<params::VEH_BAT_RATE> bat_rate_;
};

}  // namespace omnindt::vehicle
