#pragma once
// Stands in for the commander and the flight mode manager in scenarios that test the control
// chain alone: arms (vehicle_control_mode) and streams a position setpoint.

#include <cmath>

#include "platform/time.hpp"
#include "uorb/Publication.hpp"
#include "uorb/topics/trajectory_setpoint.hpp"
#include "uorb/topics/vehicle_control_mode.hpp"

namespace omnindt::test {

class Pilot {
 public:
  void arm() {
    vehicle_control_mode_s m{};
    m.timestamp = hrt_absolute_time();
    m.flag_armed = true;
    m.flag_control_position_enabled = m.flag_control_velocity_enabled = m.flag_control_attitude_enabled = true;
    m.flag_control_rates_enabled = m.flag_control_allocation_enabled = true;
    mode_pub_.publish(m);
  }
  void goto_position(double n, double e, double d, double yaw = 0.0) {
    trajectory_setpoint_s t{};
    t.timestamp = hrt_absolute_time();
    t.position[0] = static_cast<float>(n);
    t.position[1] = static_cast<float>(e);
    t.position[2] = static_cast<float>(d);
    for (int k = 0; k < 3; ++k) t.velocity[k] = t.acceleration[k] = t.jerk[k] = NAN;
    t.yaw = static_cast<float>(yaw);
    t.yawspeed = NAN;
    traj_pub_.publish(t);
  }

 private:
  uORB::Publication<vehicle_control_mode_s> mode_pub_{ORB_ID(vehicle_control_mode)};
  uORB::Publication<trajectory_setpoint_s> traj_pub_{ORB_ID(trajectory_setpoint)};
};

}  // namespace omnindt::test
