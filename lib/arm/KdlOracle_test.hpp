#pragma once
// urdfdom -> KDL::Chain, written independently of ArmModel (same conventions as kdl_parser,
// which we do not use: it pulls in ROS 1). For the oracle tests and the benchmark only.

#include <algorithm>
#include <string>
#include <vector>

#include <kdl/chain.hpp>
#include <urdf_parser/urdf_parser.h>

#include "arm/ArmModel.hpp"

namespace omnindt::arm {

inline KDL::Frame toKdl(const urdf::Pose &p) {
  return KDL::Frame(KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
                    KDL::Vector(p.position.x, p.position.y, p.position.z));
}

inline KDL::RigidBodyInertia toKdl(const urdf::InertialSharedPtr &in) {
  if (!in) {
    return KDL::RigidBodyInertia::Zero();
  }
  const KDL::Frame origin = toKdl(in->origin);
  const KDL::RotationalInertia local(in->ixx, in->iyy, in->izz, in->ixy, in->ixz, in->iyz);
  const KDL::RigidBodyInertia rotated = origin.M * KDL::RigidBodyInertia(0.0, KDL::Vector::Zero(), local);
  return KDL::RigidBodyInertia(in->mass, origin.p, rotated.getRotationalInertia());
}

struct KdlArm {
  KDL::Chain chain;
  std::vector<int> revolute_segments;  // segment index of each moving joint
  int ft_segment{-1};
};

inline KdlArm toKdlChain(const std::string &path, const FrameNames &names = {}) {
  const auto model = urdf::parseURDFFile(path);
  std::vector<const urdf::Link *> links;
  links.reserve(64);
  for (const urdf::Link *link = model->getLink(names.tool).get(); link != nullptr && link->name != names.base;
       link = link->getParent().get()) {
    links.push_back(link);
  }
  std::reverse(links.begin(), links.end());
  KdlArm arm;
  for (const urdf::Link *link : links) {
    const urdf::Joint *joint = link->parent_joint.get();
    const KDL::Frame origin = toKdl(joint->parent_to_joint_origin_transform);
    const KDL::Joint kdl_joint =
        joint->type == urdf::Joint::REVOLUTE
            ? KDL::Joint(joint->name, origin.p, origin.M * KDL::Vector(joint->axis.x, joint->axis.y, joint->axis.z),
                         KDL::Joint::RotAxis)
            : KDL::Joint(joint->name, KDL::Joint::None);
    if (joint->type == urdf::Joint::REVOLUTE) {
      arm.revolute_segments.push_back(static_cast<int>(arm.chain.getNrOfSegments()));
    }
    if (link->name == names.ft_sensor) {
      arm.ft_segment = static_cast<int>(arm.chain.getNrOfSegments());
    }
    arm.chain.addSegment(KDL::Segment(link->name, kdl_joint, origin, toKdl(link->inertial)));
  }
  return arm;
}

}  // namespace omnindt::arm
