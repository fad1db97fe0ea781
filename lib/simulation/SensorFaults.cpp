#include "simulation/SensorFaults.hpp"

#include <cmath>
#include <limits>

namespace omnindt::sim {

bool FtSensorFault::apply(const Wrench6 &felt, double full_scale_force_n, double full_scale_torque_nm,
                          Wrench6 &reported) const {
  switch (kind) {
    case Kind::kDropout:
      return false;
    case Kind::kNotFinite:
      reported.setConstant(std::numeric_limits<double>::quiet_NaN());
      return true;
    case Kind::kSaturated:
      for (int k = 0; k < 6; ++k) {
        const double scale = k < 3 ? full_scale_force_n : full_scale_torque_nm;
        reported[k] = std::copysign(scale, felt[k] + bias_jump[k]);
      }
      return true;
    case Kind::kNone:
      break;
  }
  reported = felt + bias_jump;
  return true;
}

const char *toString(FtSensorFault::Kind kind) {
  switch (kind) {
    case FtSensorFault::Kind::kNone: return "none";
    case FtSensorFault::Kind::kDropout: return "dropout";
    case FtSensorFault::Kind::kNotFinite: return "nan";
    case FtSensorFault::Kind::kSaturated: return "saturated";
  }
  return "?";
}

}  // namespace omnindt::sim
