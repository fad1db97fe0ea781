#pragma once

// Kinematic and inertial model of the 5-DoF NDT arm, loaded once from a URDF (urdfdom).
//
// Frames and conventions
//  - Everything is expressed in the arm base frame (the URDF's base link; for the NDT arm
//    x forward, y right, z down). The mounting pose on the airframe is applied by the caller.
//  - Geometric Jacobian J (6x5): rows [linear velocity; angular velocity] (KDL order), both in
//    the base frame, linear part of the tool-tip point. J̇q̇ is the matching bias acceleration
//    (tool-tip point acceleration and angular acceleration at q̈ = 0).
//  - Gravity torques: joint torques that hold the arm still against the gravity acceleration
//    vector g given in the base frame (e.g. (0, 0, +9.81) for a level FRD mount). KDL sign.
//  - Wrenches are [force; moment]. baseReactionWrench() is what the arm exerts on the airframe,
//    moment about the base origin.
// Limits: exactly kJoints revolute joints in a serial chain (the base link's subtree must be one
// path ending at the tool frame; fixed joints may appear anywhere); the F/T frame must lie after
// the last moving joint; the root link's inertia is ignored (it is part of the airframe). The
// per-cycle functions are allocation-free; loading is not (it runs at start).

#include <array>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "util/Expected.hpp"

namespace omnindt::arm {

inline constexpr int kJoints = 5;

using JointVector = Eigen::Matrix<double, kJoints, 1>;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Jacobian = Eigen::Matrix<double, 6, kJoints>;
using JacobianPinv = Eigen::Matrix<double, kJoints, 6>;
using Pose = Eigen::Isometry3d;

struct FrameNames {
  std::string base{"arm_base"};
  std::string ft_sensor{"ft_sensor"};
  std::string tool{"tool_tip"};
};

struct JointLimits {
  JointVector lower;     // [rad]
  JointVector upper;     // [rad]
  JointVector velocity;  // [rad/s]
  JointVector effort;    // [N m]
};

// A rigid body's mass properties in some frame.
struct MassProperties {
  double mass{0.0};                                        // [kg]
  Eigen::Vector3d com{Eigen::Vector3d::Zero()};            // [m]
  Eigen::Matrix3d inertia{Eigen::Matrix3d::Zero()};        // about the CoM [kg m^2]
};

// One configuration's kinematics: what the control law needs, computed in one pass.
struct Kinematics {
  std::array<Pose, kJoints> joint_frames;  // frame of each joint after its rotation, in base
  Pose ft_pose;                            // F/T sensor frame in base
  Pose tool_pose;                          // tool tip frame in base
  Jacobian jacobian;                       // geometric, tool tip, base frame, [v; w]
  Vector6 jacobian_dot_qdot;               // J̇q̇ at the tool tip, base frame, [a; alpha]
};

// Everything a simulated arm needs per step, from one forward pass (the separate functions
// below each do their own pass).
struct PlantEvaluation {
  Pose tool_pose;                    // tool tip in base
  Pose ft_pose;                      // F/T frame in base
  Eigen::Vector3d tip_velocity;      // J_v q̇: tool tip linear velocity, base frame
  Vector6 reaction;                  // baseReactionWrench(q, q̇, q̈, gravity, contact)
  JointVector gravity_torques;       // gravityTorques(q, gravity)
  MassProperties composite;          // the whole arm: mass, CoM and inertia about it, base frame
};

class ArmModel {
public:
  static Expected<ArmModel> fromFile(const std::string &path, const FrameNames &names = {});
  static Expected<ArmModel> fromString(const std::string &urdf_xml, const FrameNames &names = {});

  // --- per-cycle, allocation-free ---
  void computeKinematics(const JointVector &q, const JointVector &qd, Kinematics &out) const;
  void jointFrames(const JointVector &q, std::array<Pose, kJoints> &frames) const;
  Pose toolPose(const JointVector &q) const;
  Pose ftPose(const JointVector &q) const;
  Jacobian jacobian(const JointVector &q) const;
  Vector6 jacobianDotQdot(const JointVector &q, const JointVector &qd) const;
  // Arm centre of mass (all moving links plus links fixed to the base, not the root link).
  Eigen::Vector3d centerOfMass(const JointVector &q) const;
  JointVector gravityTorques(const JointVector &q, const Eigen::Vector3d &gravity_base) const;
  // Wrench [force; moment about the base origin] the arm exerts on the airframe at its base,
  // from gravity, the links' motion (Newton-Euler, base treated as inertial) and the contact
  // wrench the environment exerts on the tool ([force; moment] about the tool tip, base frame).
  Vector6 baseReactionWrench(const JointVector &q, const JointVector &qd, const JointVector &qdd,
                             const Eigen::Vector3d &gravity_base, const Vector6 &tool_contact_wrench) const;
  // All of the above that a plant needs, in one pass (same results as the separate calls).
  // with_statics false skips the gravity torques and the composite inertia (the tool and F/T
  // poses, the tip velocity, the reaction and the composite mass and CoM are always made).
  void evaluatePlant(const JointVector &q, const JointVector &qd, const JointVector &qdd,
                     const Eigen::Vector3d &gravity_base, const Vector6 &tool_contact_wrench,
                     PlantEvaluation &out, bool with_statics = true) const;
  // The same from a configuration's kinematics already computed (no second forward pass).
  void evaluatePlant(const Kinematics &kin, const JointVector &qd, const JointVector &qdd,
                     const Eigen::Vector3d &gravity_base, const Vector6 &tool_contact_wrench,
                     PlantEvaluation &out, bool with_statics = true) const;

  // --- model data ---
  double mass() const { return total_mass_kg_; }
  // What the F/T sensor carries: links at and beyond the F/T frame, in the F/T frame.
  const MassProperties &ftPayload() const { return ft_payload_; }
  const JointLimits &limits() const { return limits_; }
  const std::array<std::string, kJoints> &jointNames() const { return joint_names_; }
  const FrameNames &frameNames() const { return names_; }
  // Body rigidly attached after joint i, in joint i's frame (after its rotation).
  const MassProperties &linkBody(int i) const { return bodies_[static_cast<size_t>(i)]; }

private:
  struct Pass;  // per-joint origins and axes in base frame
  void forwardPass(const JointVector &q, Pass &pass) const;
  void evaluatePass(const Pass &pass, const JointVector &qd, const JointVector &qdd,
                    const Eigen::Vector3d &gravity_base, const Vector6 &tool_contact_wrench, PlantEvaluation &out,
                    bool with_statics) const;

  FrameNames names_;
  std::array<std::string, kJoints> joint_names_;
  std::array<Pose, kJoints> parent_to_joint_;    // previous joint frame (or base) -> joint frame
  std::array<Eigen::Vector3d, kJoints> axis_;    // unit axis in joint frame
  std::array<MassProperties, kJoints> bodies_;   // in joint frame after rotation
  MassProperties base_fixed_body_;               // links fixed to the base (not the root link)
  Pose last_joint_to_ft_{Pose::Identity()};
  Pose ft_to_tool_{Pose::Identity()};
  MassProperties ft_payload_;
  JointLimits limits_;
  double total_mass_kg_{0.0};
};

}  // namespace omnindt::arm
