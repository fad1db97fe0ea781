// The URDF loading wrapper (lib/arm ArmModel::fromString, what arm_sim and arm_controller load
// ROMFS/urdf/ndt_arm.urdf with): arbitrary XML in. A model that loads is evaluated once at the
// zero and at a fuzzed joint vector; its mass properties must be finite.

#include <cmath>
#include <cstdint>
#include <string>

#include "FuzzSupport.hpp"
#include "arm/ArmModel.hpp"

using omnindt::arm::ArmModel;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  const std::string xml(reinterpret_cast<const char *>(data), size);
  auto model = ArmModel::fromString(xml);
  if (!model) {
    if (model.error().empty()) __builtin_trap();
    return 0;
  }
  const ArmModel &m = model.value();
  omnindt::arm::JointVector q = omnindt::arm::JointVector::Zero();
  for (int pass = 0; pass < 2; ++pass) {
    const Eigen::Vector3d com = m.centerOfMass(q);
    const auto tau = m.gravityTorques(q, Eigen::Vector3d(0, 0, 9.81));
    if (!com.allFinite() || !tau.allFinite()) __builtin_trap();
    q.setConstant(0.7);
  }
  return 0;
}
