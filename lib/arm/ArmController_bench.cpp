// One interaction-controller step (FK, J, J̇q̇, damped pseudo-inverse, law, integration) against
// the same kinematics from KDL solvers plus a per-call SVD pseudo-inverse, in the same run.
#include <benchmark/benchmark.h>
#include <Eigen/SVD>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>

#include "arm/ArmModel.hpp"
#include "arm/DampedPseudoInverse.hpp"
#include "arm/InteractionController.hpp"
#include "arm/KdlOracle_test.hpp"
#include "ratio_reporter.hpp"

namespace {

using namespace omnindt::arm;

const std::string kUrdf = OMNINDT_ARM_URDF;

JointVector workingPose() { return (JointVector() << 0.0, 0.6, -1.2, 0.6, 0.0).finished(); }

void BM_ControllerStep(benchmark::State &state) {
  const ArmModel model = ArmModel::fromFile(kUrdf).value();
  InteractionController controller(model, InteractionConfig{});
  controller.reset(workingPose());
  InteractionSetpoint sp;
  sp.desired_tool = model.toolPose(workingPose());
  sp.requested = InteractionPhase::Contact;
  InteractionInput in;
  in.ft_valid = true;
  in.ft_wrench << -3.5, 0.01, 0.02, 0.001, 0.0, 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(controller.update(sp, in).position.data());
  }
}
BENCHMARK(BM_ControllerStep);

void BM_ModelKinematicsAndPinv(benchmark::State &state) {
  const ArmModel model = ArmModel::fromFile(kUrdf).value();
  const JointVector q = workingPose();
  const JointVector qd = JointVector::Constant(0.1);
  Kinematics k;
  for (auto _ : state) {
    model.computeKinematics(q, qd, k);
    const PseudoInverseResult p = dampedPseudoInverse(k.jacobian, 0.02, 0.05);
    benchmark::DoNotOptimize(p.pinv.data());
    benchmark::DoNotOptimize(k.jacobian_dot_qdot.data());
  }
}
BENCHMARK(BM_ModelKinematicsAndPinv);

void BM_KdlKinematicsAndSvdPinv(benchmark::State &state) {
  const KdlArm arm = toKdlChain(kUrdf);
  KDL::ChainFkSolverPos_recursive fk(arm.chain);
  KDL::ChainJntToJacSolver jac(arm.chain);
  KDL::ChainJntToJacDotSolver jacDot(arm.chain);
  KDL::JntArray q(kJoints), qd(kJoints);
  q.data = workingPose();
  qd.data = JointVector::Constant(0.1);
  KDL::Frame tool, ft;
  KDL::Jacobian j(kJoints);
  KDL::Twist jdqd;
  for (auto _ : state) {
    fk.JntToCart(q, tool);
    fk.JntToCart(q, ft, arm.ft_segment + 1);
    jac.JntToJac(q, j);
    jacDot.JntToJacDot(KDL::JntArrayVel(q, qd), jdqd);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(j.data, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::VectorXd s = svd.singularValues();
    const Eigen::MatrixXd pinv =
        svd.matrixV() * (s.array() / (s.array().square() + 0.0)).matrix().asDiagonal() * svd.matrixU().transpose();
    benchmark::DoNotOptimize(pinv.data());
    benchmark::DoNotOptimize(jdqd.vel.data);
  }
}
BENCHMARK(BM_KdlKinematicsAndSvdPinv);

void BM_KdlFkAndJacobianOnly(benchmark::State &state) {
  const KdlArm arm = toKdlChain(kUrdf);
  KDL::ChainFkSolverPos_recursive fk(arm.chain);
  KDL::ChainJntToJacSolver jac(arm.chain);
  KDL::JntArray q(kJoints);
  q.data = workingPose();
  KDL::Frame tool;
  KDL::Jacobian j(kJoints);
  for (auto _ : state) {
    fk.JntToCart(q, tool);
    jac.JntToJac(q, j);
    benchmark::DoNotOptimize(j.data.data());
  }
}
BENCHMARK(BM_KdlFkAndJacobianOnly);

}  // namespace

// The kinematic core (FK, J, J-dot q-dot, pseudo-inverse) is the part both implementations
// share: its ratio carries the target (<= 0.5). The full step (law, phases, limits,
// base reaction) is shown against the same KDL core for scale.
int main(int argc, char **argv) {
  return bench::run_with_ratios(argc, argv,
                                {{"BM_ModelKinematicsAndPinv", "BM_KdlKinematicsAndSvdPinv", 0.5},
                                 {"BM_ControllerStep", "BM_KdlKinematicsAndSvdPinv", 0}});
}
