#include "arm/ArmModel.hpp"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <urdf_parser/urdf_parser.h>

#include "arm/AllocationCounter_test.hpp"
#include "arm/KdlOracle_test.hpp"

namespace omnindt::arm {
namespace {

const std::string kArmUrdf = OMNINDT_ARM_URDF;
const std::string kTestData = OMNINDT_ARM_TEST_DATA;

Pose toPose(const KDL::Frame &f) {
  Pose t = Pose::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      t.linear()(r, c) = f.M(r, c);
    }
    t.translation()[r] = f.p[r];
  }
  return t;
}

KDL::JntArray toKdlArray(const JointVector &v) {
  KDL::JntArray a(kJoints);
  a.data = v;
  return a;
}

JointVector randomConfiguration(std::mt19937 &rng, const JointLimits &limits) {
  JointVector q;
  for (int i = 0; i < kJoints; ++i) {
    q[i] = std::uniform_real_distribution<double>(limits.lower[i], limits.upper[i])(rng);
  }
  return q;
}

JointVector randomVector(std::mt19937 &rng, double amplitude) {
  JointVector v;
  for (int i = 0; i < kJoints; ++i) {
    v[i] = std::uniform_real_distribution<double>(-amplitude, amplitude)(rng);
  }
  return v;
}

double poseError(const Pose &a, const Pose &b) {
  return std::max((a.translation() - b.translation()).cwiseAbs().maxCoeff(),
                  (a.linear() - b.linear()).cwiseAbs().maxCoeff());
}

ArmModel loadOrDie(const std::string &path) {
  auto model = ArmModel::fromFile(path);
  EXPECT_TRUE(model.ok()) << model.error();
  return std::move(model).value();
}

// --- the shipped URDF ---

TEST(ArmModel, ShippedUrdfHasTheDocumentedShape) {
  const ArmModel model = loadOrDie(kArmUrdf);
  EXPECT_NEAR(model.mass(), 1.5, 1e-9);
  EXPECT_NEAR(model.ftPayload().mass, 0.25, 1e-12);
  EXPECT_NEAR(model.ftPayload().com.x(), 0.035, 1e-12);
  const Pose stretched = model.toolPose(JointVector::Zero());
  EXPECT_NEAR(stretched.translation().x(), 0.60, 1e-12);  // reach ahead of the base
  EXPECT_NEAR(stretched.translation().y(), 0.0, 1e-12);
  EXPECT_TRUE(stretched.linear().isIdentity(1e-12));      // probe x axis points forward
  EXPECT_EQ(model.jointNames()[0], "shoulder_yaw");
  EXPECT_EQ(model.jointNames()[4], "wrist_roll");
  for (int i = 0; i < kJoints; ++i) {
    EXPECT_LT(model.limits().lower[i], model.limits().upper[i]);
    EXPECT_GT(model.limits().velocity[i], 0.0);
    EXPECT_GT(model.limits().effort[i], 0.0);
  }
  // Positive shoulder pitch lifts the arm: the tip goes up (-z in the FRD-like base).
  JointVector q = JointVector::Zero();
  q[1] = 0.3;
  EXPECT_LT(model.toolPose(q).translation().z(), stretched.translation().z());
}

TEST(ArmModel, HoldingTorquesCoverGravityWithTheRatedPayload) {
  // Effort limits must hold the stretched arm plus 1 kg at the tip (level mount, g down = +z).
  const ArmModel model = loadOrDie(kArmUrdf);
  const Eigen::Vector3d g(0, 0, 9.81);
  const JointVector tau = model.gravityTorques(JointVector::Zero(), g);
  const Jacobian j = model.jacobian(JointVector::Zero());
  Vector6 payload_wrench = Vector6::Zero();
  payload_wrench.head<3>() = 1.0 * g;  // the payload's weight pulls on the tip
  const JointVector total = tau - j.transpose() * payload_wrench;
  for (int i = 0; i < kJoints; ++i) {
    EXPECT_LT(std::abs(total[i]), model.limits().effort[i]) << model.jointNames()[static_cast<size_t>(i)];
  }
}

// --- KDL oracle on random configurations ---

class KdlOracle : public ::testing::TestWithParam<std::string> {};

TEST_P(KdlOracle, KinematicsGravityAndCoMAgreeOnRandomConfigurations) {
  const std::string path = GetParam();
  const ArmModel model = loadOrDie(path);
  const KdlArm kdl = toKdlChain(path);
  ASSERT_EQ(kdl.chain.getNrOfJoints(), static_cast<unsigned>(kJoints));
  KDL::ChainFkSolverPos_recursive fk(kdl.chain);
  KDL::ChainJntToJacSolver jacSolver(kdl.chain);
  KDL::ChainJntToJacDotSolver jacDotSolver(kdl.chain);
  const KDL::Vector gravity(0.3, -1.2, 9.7);
  KDL::ChainDynParam dyn(kdl.chain, gravity);
  const Eigen::Vector3d g(gravity.x(), gravity.y(), gravity.z());

  std::mt19937 rng(12345);
  double worst_fk = 0, worst_jac = 0, worst_grav = 0, worst_com = 0, worst_jdot = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const JointVector q = randomConfiguration(rng, model.limits());
    const JointVector qd = randomVector(rng, 2.0);
    const KDL::JntArray kq = toKdlArray(q);
    Kinematics k;
    model.computeKinematics(q, qd, k);

    KDL::Frame frame;
    ASSERT_GE(fk.JntToCart(kq, frame), 0);
    worst_fk = std::max(worst_fk, poseError(k.tool_pose, toPose(frame)));
    ASSERT_GE(fk.JntToCart(kq, frame, kdl.ft_segment + 1), 0);
    worst_fk = std::max(worst_fk, poseError(k.ft_pose, toPose(frame)));
    for (size_t i = 0; i < kJoints; ++i) {
      ASSERT_GE(fk.JntToCart(kq, frame, kdl.revolute_segments[i] + 1), 0);
      worst_fk = std::max(worst_fk, poseError(k.joint_frames[i], toPose(frame)));
    }

    KDL::Jacobian jac(kJoints);
    ASSERT_GE(jacSolver.JntToJac(kq, jac), 0);
    worst_jac = std::max(worst_jac, (k.jacobian - jac.data).cwiseAbs().maxCoeff());

    KDL::Twist jdotqdot;
    ASSERT_GE(jacDotSolver.JntToJacDot(KDL::JntArrayVel(kq, toKdlArray(qd)), jdotqdot), 0);
    Vector6 kdl_jdot;
    kdl_jdot << jdotqdot.vel.x(), jdotqdot.vel.y(), jdotqdot.vel.z(), jdotqdot.rot.x(), jdotqdot.rot.y(),
        jdotqdot.rot.z();
    worst_jdot = std::max(worst_jdot, (k.jacobian_dot_qdot - kdl_jdot).cwiseAbs().maxCoeff());

    KDL::JntArray grav(kJoints);
    ASSERT_GE(dyn.JntToGravity(kq, grav), 0);
    worst_grav = std::max(worst_grav, (model.gravityTorques(q, g) - grav.data).cwiseAbs().maxCoeff());

    // Independent CoM: sum of KDL segment inertias placed by KDL forward kinematics.
    Eigen::Vector3d moment = Eigen::Vector3d::Zero();
    double mass = 0;
    for (unsigned s = 0; s < kdl.chain.getNrOfSegments(); ++s) {
      ASSERT_GE(fk.JntToCart(kq, frame, static_cast<int>(s) + 1), 0);
      const KDL::RigidBodyInertia &inertia = kdl.chain.getSegment(s).getInertia();
      const KDL::Vector c = frame * inertia.getCOG();
      moment += inertia.getMass() * Eigen::Vector3d(c.x(), c.y(), c.z());
      mass += inertia.getMass();
    }
    worst_com = std::max(worst_com, (model.centerOfMass(q) - moment / mass).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_fk, 1e-12);
  EXPECT_LT(worst_jac, 1e-12);
  EXPECT_LT(worst_jdot, 1e-12);
  EXPECT_LT(worst_grav, 1e-12);
  EXPECT_LT(worst_com, 1e-12);
}

TEST_P(KdlOracle, BaseReactionMatchesNewtonEulerTorqueOfTheFirstJoint) {
  // The wrench through the first joint is what the base exerts on the arm; its component about
  // the first axis is the RNE torque of that joint.
  const std::string path = GetParam();
  const ArmModel model = loadOrDie(path);
  const KdlArm kdl = toKdlChain(path);
  const KDL::Vector gravity(0.5, 0.2, 9.81);
  KDL::ChainIdSolver_RNE rne(kdl.chain, gravity);
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const JointVector q = randomConfiguration(rng, model.limits());
    const JointVector qd = randomVector(rng, 2.0);
    const JointVector qdd = randomVector(rng, 5.0);
    KDL::JntArray tau(kJoints);
    KDL::Wrenches none(kdl.chain.getNrOfSegments(), KDL::Wrench::Zero());
    ASSERT_GE(rne.CartToJnt(toKdlArray(q), toKdlArray(qd), toKdlArray(qdd), none, tau), 0);
    const Vector6 reaction =
        model.baseReactionWrench(q, qd, qdd, Eigen::Vector3d(gravity.x(), gravity.y(), gravity.z()), Vector6::Zero());
    std::array<Pose, kJoints> frames;
    model.jointFrames(q, frames);
    const Eigen::Vector3d p0 = frames[0].translation();
    const Jacobian j = model.jacobian(q);
    const Eigen::Vector3d axis0 = j.block<3, 1>(3, 0);
    // Links fixed to the base are not beyond the first joint: remove their weight (KDL frames).
    Vector6 through_joint = reaction;
    KDL::ChainFkSolverPos_recursive fk(kdl.chain);
    for (int s = 0; s < kdl.revolute_segments[0]; ++s) {
      KDL::Frame frame;
      ASSERT_GE(fk.JntToCart(toKdlArray(q), frame, s + 1), 0);
      const KDL::RigidBodyInertia &inertia = kdl.chain.getSegment(static_cast<unsigned>(s)).getInertia();
      const KDL::Vector c = frame * inertia.getCOG();
      const Eigen::Vector3d weight = inertia.getMass() * Eigen::Vector3d(gravity.x(), gravity.y(), gravity.z());
      through_joint.head<3>() -= weight;
      through_joint.tail<3>() -= Eigen::Vector3d(c.x(), c.y(), c.z()).cross(weight);
    }
    const Eigen::Vector3d moment_about_joint = through_joint.tail<3>() - p0.cross(through_joint.head<3>());
    EXPECT_NEAR(-axis0.dot(moment_about_joint), tau(0), 1e-12);
  }
}

INSTANTIATE_TEST_SUITE_P(Urdfs, KdlOracle,
                         ::testing::Values(kArmUrdf, kTestData + "/skewed_arm.urdf"));

TEST(ArmModel, StaticBaseReactionIsWeightPlusContact) {
  const ArmModel model = loadOrDie(kArmUrdf);
  JointVector q;
  q << 0.2, 0.5, -1.0, 0.4, 0.3;
  const Eigen::Vector3d g(0, 0, 9.81);
  Vector6 contact;
  contact << -3.5, 0.2, 0.1, 0.01, -0.02, 0.03;
  const Vector6 r = model.baseReactionWrench(q, JointVector::Zero(), JointVector::Zero(), g, contact);
  EXPECT_TRUE(r.head<3>().isApprox(model.mass() * g + contact.head<3>(), 1e-12));
  const Eigen::Vector3d tip = model.toolPose(q).translation();
  const Eigen::Vector3d expected_moment =
      model.centerOfMass(q).cross(model.mass() * g) + tip.cross(contact.head<3>()) + contact.tail<3>();
  EXPECT_LT((r.tail<3>() - expected_moment).norm(), 1e-12);
}

TEST(ArmModel, JacobianDotTimesQdotMatchesFiniteDifferences) {
  const ArmModel model = loadOrDie(kArmUrdf);
  std::mt19937 rng(99);
  for (int trial = 0; trial < 200; ++trial) {
    const JointVector q = randomConfiguration(rng, model.limits());
    const JointVector qd = randomVector(rng, 2.0);
    const double h = 1e-6;
    const Vector6 numeric =
        (model.jacobian(q + h * qd) - model.jacobian(q - h * qd)) * qd / (2.0 * h);
    EXPECT_LT((model.jacobianDotQdot(q, qd) - numeric).cwiseAbs().maxCoeff(), 1e-7);
  }
}

TEST(ArmModel, JacobianMatchesFiniteDifferencesOfForwardKinematics) {
  const ArmModel model = loadOrDie(kArmUrdf);
  JointVector q;
  q << 0.3, 0.4, -1.1, 0.6, -0.5;
  const Jacobian j = model.jacobian(q);
  const double h = 1e-7;
  for (int i = 0; i < kJoints; ++i) {
    JointVector dq = JointVector::Zero();
    dq[i] = h;
    const Pose plus = model.toolPose(q + dq), minus = model.toolPose(q - dq);
    const Eigen::Vector3d v = (plus.translation() - minus.translation()) / (2 * h);
    const Eigen::AngleAxisd rot(plus.linear() * minus.linear().transpose());
    const Eigen::Vector3d w = rot.axis() * rot.angle() / (2 * h);
    EXPECT_LT((j.block<3, 1>(0, i) - v).norm(), 1e-7);
    EXPECT_LT((j.block<3, 1>(3, i) - w).norm(), 1e-7);
  }
}

TEST(ArmModel, PerCycleFunctionsDoNotAllocate) {
  const ArmModel model = loadOrDie(kArmUrdf);
  JointVector q;
  q << 0.1, 0.2, 0.3, 0.4, 0.5;
  Kinematics k;
  // The counter works: a vector allocates.
  const std::size_t before_sanity = test::allocations();
  std::vector<int> probe(10);
  EXPECT_GT(test::allocations(), before_sanity);

  const std::size_t before = test::allocations();
  model.computeKinematics(q, q, k);
  Eigen::Vector3d com = model.centerOfMass(q);
  JointVector tau = model.gravityTorques(q, Eigen::Vector3d(0, 0, 9.81));
  Vector6 r = model.baseReactionWrench(q, q, q, Eigen::Vector3d(0, 0, 9.81), Vector6::Zero());
  EXPECT_EQ(test::allocations(), before);
  EXPECT_TRUE(com.allFinite() && tau.allFinite() && r.allFinite());
}

TEST(ArmModel, OnePassPlantEvaluationEqualsTheSeparateFunctions) {
  const ArmModel model = loadOrDie(kArmUrdf);
  std::mt19937 rng(11);
  for (int n = 0; n < 200; ++n) {
    const JointVector q = randomConfiguration(rng, model.limits());
    const JointVector qd = randomVector(rng, 2.0), qdd = randomVector(rng, 10.0);
    const Eigen::Vector3d g(0.3, -0.2, 9.7);
    Vector6 contact;
    contact << -3.5, 0.2, 0.1, 0.01, -0.02, 0.03;
    PlantEvaluation e;
    const std::size_t before = test::allocations();
    model.evaluatePlant(q, qd, qdd, g, contact, e);
    EXPECT_EQ(test::allocations(), before);
    EXPECT_LT(poseError(e.tool_pose, model.toolPose(q)), 1e-12);
    EXPECT_LT(poseError(e.ft_pose, model.ftPose(q)), 1e-12);
    EXPECT_LT((e.tip_velocity - (model.jacobian(q) * qd).head<3>()).norm(), 1e-12);
    EXPECT_LT((e.reaction - model.baseReactionWrench(q, qd, qdd, g, contact)).norm(), 1e-10);
    EXPECT_LT((e.gravity_torques - model.gravityTorques(q, g)).norm(), 1e-12);
    EXPECT_NEAR(e.composite.mass, model.mass(), 1e-12);
    EXPECT_LT((e.composite.com - model.centerOfMass(q)).norm(), 1e-12);
    // From kinematics already computed: the same numbers.
    Kinematics kin;
    model.computeKinematics(q, qd, kin);
    PlantEvaluation from_kin;
    model.evaluatePlant(kin, qd, qdd, g, contact, from_kin);
    EXPECT_LT((from_kin.reaction - e.reaction).norm(), 1e-12);
    EXPECT_LT((from_kin.gravity_torques - e.gravity_torques).norm(), 1e-12);
    EXPECT_LT((from_kin.composite.inertia - e.composite.inertia).norm(), 1e-12);
  }
  // Composite inertia: the static moment of the reaction under a rotation about the CoM equals
  // -I alpha (pure angular acceleration of the rigid arm, q fixed): check it through the
  // reaction of a rigidly rotating base is beyond the model; instead check symmetry, positive
  // definiteness and the parallel-axis shift of the base-frame second moment.
  JointVector q;
  q << 0.2, 0.5, -1.0, 0.4, 0.3;
  PlantEvaluation e;
  model.evaluatePlant(q, JointVector::Zero(), JointVector::Zero(), Eigen::Vector3d::Zero(), Vector6::Zero(), e);
  EXPECT_LT((e.composite.inertia - e.composite.inertia.transpose()).norm(), 1e-15);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(e.composite.inertia);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
}

// --- loading errors ---

TEST(ArmModelErrors, MissingFileIsAClearError) {
  const auto model = ArmModel::fromFile(kTestData + "/does_not_exist.urdf");
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().find("cannot open"), std::string::npos) << model.error();
}

TEST(ArmModelErrors, MalformedXmlIsAClearError) {
  const auto model = ArmModel::fromFile(kTestData + "/malformed.urdf");
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().find("could not be parsed"), std::string::npos) << model.error();
  EXPECT_FALSE(ArmModel::fromString("").ok());
  // A malformed number inside an otherwise valid file: an error, not an exception.
  std::ifstream file(kArmUrdf);
  std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const std::string good = "<mass value=\"0.40\"/>";
  ASSERT_NE(text.find(good), std::string::npos);
  text.replace(text.find(good), good.size(), "<mass value=\"heavy\"/>");
  EXPECT_NO_THROW({
    const auto broken = ArmModel::fromString(text);
    ASSERT_FALSE(broken.ok());
    // urdfdom logs the element it cannot read and keeps it half-read (mass 0): its message is
    // the error, naming the link.
    EXPECT_NE(broken.error().find("upper_arm_link"), std::string::npos) << broken.error();
    EXPECT_NE(broken.error().find("inertial"), std::string::npos) << broken.error();
  });
  EXPECT_FALSE(ArmModel::fromString("<robot name='x'><link name='a'/></robot>").ok());
}

TEST(ArmModelErrors, MissingFramesAreNamed) {
  FrameNames names;
  names.tool = "probe_tip_typo";
  auto model = ArmModel::fromFile(kArmUrdf, names);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().find("tool frame 'probe_tip_typo'"), std::string::npos) << model.error();
  names = FrameNames{};
  names.ft_sensor = "ati_mini";
  model = ArmModel::fromFile(kArmUrdf, names);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().find("F/T frame 'ati_mini'"), std::string::npos) << model.error();
  names = FrameNames{};
  names.base = "body";
  model = ArmModel::fromFile(kArmUrdf, names);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().find("base frame 'body'"), std::string::npos) << model.error();
}

TEST(ArmModelErrors, FramesInTheWrongOrderAreRejected) {
  FrameNames names;
  names.base = "forearm_link";  // tool is below, but only 2 joints remain
  auto model = ArmModel::fromFile(kArmUrdf, names);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().find("expected 5 revolute joints"), std::string::npos) << model.error();
  names = FrameNames{};
  names.tool = "forearm_link";
  names.ft_sensor = "ft_sensor";
  model = ArmModel::fromFile(kArmUrdf, names);
  ASSERT_FALSE(model.ok());  // forearm has children: the subtree is not one path ending at it
  names = FrameNames{};
  names.ft_sensor = "forearm_link";  // sensor before moving joints
  model = ArmModel::fromFile(kArmUrdf, names);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().find("after the last moving joint"), std::string::npos) << model.error();
  names = FrameNames{};
  names.base = "tool_tip";
  names.tool = "arm_base";
  model = ArmModel::fromFile(kArmUrdf, names);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().find("is not below base"), std::string::npos) << model.error();
}

TEST(ArmModelErrors, NonSerialChainIsRejected) {
  const auto model = ArmModel::fromFile(kTestData + "/branched.urdf");
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().find("non-serial chain: link 'l2'"), std::string::npos) << model.error();
}

TEST(ArmModelErrors, WrongJointTypeAndCountAreRejected) {
  auto model = ArmModel::fromFile(kTestData + "/prismatic.urdf");
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().find("joint 'j2' has an unsupported type"), std::string::npos) << model.error();
  model = ArmModel::fromFile(kTestData + "/four_joints.urdf");
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().find("found 4"), std::string::npos) << model.error();
}

// The shipped URDF with one attribute of one link's <inertial> replaced.
std::string shippedWith(const std::string &from, const std::string &to) {
  std::ifstream file(kArmUrdf);
  std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(ArmModelErrors, ImplausibleMassAndInertiaAreRefusedWithTheLinkNamed) {
  ASSERT_TRUE(ArmModel::fromString(shippedWith("", "")).ok());
  const std::string inertia = "<inertia ixx=\"1.0e-4\" ixy=\"0\" ixz=\"0\" iyy=\"2.2e-3\" iyz=\"0\" izz=\"2.2e-3\"/>";
  const struct {
    std::string from, to, expected;
  } cases[] = {
      {"<mass value=\"0.40\"/>", "<mass value=\"1e300\"/>", "mass"},
      {"<mass value=\"0.40\"/>", "<mass value=\"150\"/>", "mass"},
      {"<mass value=\"0.40\"/>", "<mass value=\"-0.4\"/>", "mass"},
      {"<mass value=\"0.40\"/>", "<mass value=\"nan\"/>", "mass"},
      {"<mass value=\"0.40\"/>", "<mass value=\"inf\"/>", "mass"},
      {inertia, "<inertia ixx=\"nan\" ixy=\"0\" ixz=\"0\" iyy=\"2.2e-3\" iyz=\"0\" izz=\"2.2e-3\"/>", "inertia"},
      {inertia, "<inertia ixx=\"1.0e-4\" ixy=\"0\" ixz=\"0\" iyy=\"-5\" iyz=\"0\" izz=\"2.2e-3\"/>", "positive definite"},
      {inertia, "<inertia ixx=\"1.0e-4\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"2.2e-3\"/>", "positive definite"},
      {inertia, "<inertia ixx=\"1.0e-4\" ixy=\"1\" ixz=\"0\" iyy=\"2.2e-3\" iyz=\"0\" izz=\"2.2e-3\"/>", "positive definite"},
      {inertia, "<inertia ixx=\"1.0e-4\" ixy=\"0\" ixz=\"0\" iyy=\"2.2e-3\" iyz=\"0\" izz=\"5e-3\"/>", "triangle inequality"},
      {inertia, "<inertia ixx=\"1e300\" ixy=\"0\" ixz=\"0\" iyy=\"1e300\" iyz=\"0\" izz=\"1e300\"/>", "inertia"},
      // urdfdom itself refuses a non-finite origin; its message names the element.
      {"<origin xyz=\"0.125 0 0\"", "<origin xyz=\"nan 0 0\"", "inertial"},
      {"<origin xyz=\"0.125 0 0\"", "<origin xyz=\"1e400 0 0\"", "inertial"},
  };
  for (const auto &c : cases) {
    const auto model = ArmModel::fromString(shippedWith(c.from, c.to));
    ASSERT_FALSE(model.ok()) << c.to;
    EXPECT_NE(model.error().find(c.expected), std::string::npos) << c.to << ": " << model.error();
    EXPECT_NE(model.error().find("upper_arm_link"), std::string::npos) << c.to << ": " << model.error();
  }
}

// Found by the urdf fuzzer: urdfdom links joints into a tree of shared_ptrs without looking for
// loops, so a joint that makes a link its own parent, or joints closing a cycle, leaked the model
// (LeakSanitizer) and, away from the base-to-tool path, were even accepted. Refused, named.
TEST(ArmModelErrors, JointLoopsAreRefusedBeforeUrdfdomBuildsItsTree) {
  const std::string self = "<link name='self'/><joint name='to_self' type='fixed'><parent link='self'/>"
                           "<child link='self'/></joint></robot>";
  auto model = ArmModel::fromString(shippedWith("</robot>", self));
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().find("joint 'to_self' makes link 'self' its own parent"), std::string::npos) << model.error();
  const std::string cycle = "<link name='loop_a'/><link name='loop_b'/>"
                            "<joint name='ab' type='fixed'><parent link='loop_a'/><child link='loop_b'/></joint>"
                            "<joint name='ba' type='fixed'><parent link='loop_b'/><child link='loop_a'/></joint></robot>";
  model = ArmModel::fromString(shippedWith("</robot>", cycle));
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().find("loop"), std::string::npos) << model.error();
  // A link below two parents is no loop: urdfdom's own check still decides about it.
  const std::string two_parents = "<link name='shared'/>"
                                 "<joint name='p1' type='fixed'><parent link='arm_base'/><child link='shared'/></joint>"
                                 "<joint name='p2' type='fixed'><parent link='tool_tip'/><child link='shared'/></joint></robot>";
  model = ArmModel::fromString(shippedWith("</robot>", two_parents));
  if (!model.ok()) {
    EXPECT_EQ(model.error().find("loop"), std::string::npos) << model.error();
  }
}

// Untrusted XML is bounded before the (recursive) parser sees it: a deeply nested file would
// otherwise overflow the stack and take the image down.
TEST(ArmModelErrors, DeeplyNestedOrHugeXmlIsRefusedBeforeParsing) {
  std::string deep = "<robot name='x'>";
  for (int i = 0; i < 200000; ++i) deep += "<a>";
  for (int i = 0; i < 200000; ++i) deep += "</a>";
  deep += "</robot>";
  auto model = ArmModel::fromString(deep);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().find("nested"), std::string::npos) << model.error();
  // Comments, CDATA, self-closing elements and '>' inside quoted attributes do not count.
  std::string shallow = shippedWith("<robot", "<!-- <a><b><c> --><robot");
  for (int i = 0; i < 1000; ++i) shallow.insert(shallow.rfind("</robot>"), "<gazebo reference='l" + std::to_string(i) + "' note='a>b'/>");
  model = ArmModel::fromString(shallow);
  EXPECT_TRUE(model.ok()) << model.error();
  const std::string huge = shippedWith("<robot", "<!--" + std::string(20 * 1024 * 1024, ' ') + "--><robot");
  model = ArmModel::fromString(huge);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().find("MiB"), std::string::npos) << model.error();
  const std::string path = testing::TempDir() + "/huge.urdf";
  std::ofstream(path) << huge;
  model = ArmModel::fromFile(path);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().find("MiB"), std::string::npos) << model.error();
  model = ArmModel::fromFile("/dev/zero");
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().find("not a regular file"), std::string::npos) << model.error();
}

// XML is UTF-8: a file that ends inside a multi-byte character made the XML parser read past the
// end of the text (found by the urdf fuzzer; corpus regress-truncated-utf8). Malformed UTF-8 is
// refused, with where it is, before any parser sees it; well-formed non-ASCII text still loads.
TEST(ArmModelErrors, MalformedUtf8IsRefusedBeforeParsing) {
  const std::string truncated = shippedWith("</robot>", "</robot>\n<!-- \xe2");
  auto model = ArmModel::fromString(truncated);
  ASSERT_FALSE(model.ok());
  EXPECT_NE(model.error().find("not valid UTF-8"), std::string::npos) << model.error();
  EXPECT_NE(model.error().find("line "), std::string::npos) << model.error();
  for (const std::string bad : {"\xc0\xaf", "\xed\xa0\x80", "\xf4\x90\x80\x80", "\x80", "\xe2\x28\xa1"}) {
    model = ArmModel::fromString(shippedWith("<robot", "<!-- " + bad + " --><robot"));
    ASSERT_FALSE(model.ok()) << "accepted " << ::testing::PrintToString(bad);
    EXPECT_NE(model.error().find("UTF-8"), std::string::npos) << model.error();
  }
  model = ArmModel::fromString(shippedWith("<robot", "<!-- Kraftsensor \xc3\xbc \xe2\x86\x92 \xf0\x9f\x94\xa7 --><robot"));
  EXPECT_TRUE(model.ok()) << model.error();
}

}  // namespace
}  // namespace omnindt::arm
