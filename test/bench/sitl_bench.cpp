// SITL speed (issue: SITL flight): the reference mission (takeoff, 3 m forward, 10 s hold,
// land) with the full stack in lockstep on one core, reported as simulated seconds per CPU
// second of the simulating thread. Target >= 200x. The baseline is the bare dynamics step
// alone, which bounds what any stack on top of it could reach.
#include <ctime>
#include <sstream>

#include "platform/module.hpp"
#include "platform/shell.hpp"
#include "platform/work_queue.hpp"
#include "parameters/param.hpp"
#include "parameters/param_command.hpp"
#include "ratio_reporter.hpp"
#include "simulation/VehicleModel.hpp"
#include "uorb/DeviceNode.hpp"
#include "uorb/uorb_commands.hpp"

void register_sitl_modules(platform::ModuleRegistry &registry, platform::Shell &shell);

namespace {

constexpr double kMissionSeconds = 30.0;

// CPU time of this thread: "on one core" means the speed does not depend on what else the
// machine is doing (wall time on a shared 2-core machine does).
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

void BM_ReferenceMissionFullStack(benchmark::State &state) {
  double simulated = 0, wall = 0;
  for (auto _ : state) {
    uORB::Manager::instance().reset_for_tests();
    omnindt::ParamStore::instance().reset_for_tests();
    platform::LockstepExecutor exec{0};
    platform::set_executor(&exec);
    std::ostringstream out;
    platform::Shell shell(out);
    omnindt::register_param_command(shell);
    uORB::register_commands(shell);
    platform::ModuleRegistry modules;
    register_sitl_modules(modules, shell);
    shell.execute(
        "simulator start; tilt_allocator start; estimator start; omni_control start; commander start; "
        "flight_mode_manager start; rc_sim start; rc_sim play ROMFS/scenarios/takeoff_fly_hold_land.scenario");
    const double t0 = thread_cpu_s();
    exec.run_until(static_cast<hrt_abstime>(kMissionSeconds * 1e6));
    wall += thread_cpu_s() - t0;
    simulated += kMissionSeconds;
    modules.stop_all(shell);
    platform::set_executor(nullptr);
    platform::clock_use_realtime();
  }
  state.counters["sim_s_per_cpu_s"] = simulated / wall;
}
BENCHMARK(BM_ReferenceMissionFullStack)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_Baseline_DynamicsOnly(benchmark::State &state) {
  double simulated = 0, wall = 0;
  for (auto _ : state) {
    omnindt::sim::VehicleModel model(omnindt::sim::makeReferenceOcta());
    model.reset(model.restingState());
    omnindt::sim::ActuatorCommand cmd;
    for (auto &m : cmd.motors) m = 0.7;
    const double t0 = thread_cpu_s();
    for (int i = 0; i < static_cast<int>(kMissionSeconds * 1000); ++i) model.step(cmd);
    wall += thread_cpu_s() - t0;
    simulated += kMissionSeconds;
  }
  state.counters["sim_s_per_cpu_s"] = simulated / wall;
}
BENCHMARK(BM_Baseline_DynamicsOnly)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

int main(int argc, char **argv) {
  // Ratio = stack speed / dynamics-only speed (how much of the budget the stack uses).
  return bench::run_with_ratios(argc, argv,
                                {{"BM_ReferenceMissionFullStack/iterations:3", "BM_Baseline_DynamicsOnly/iterations:3", 0,
                                  "sim_s_per_cpu_s"}});
}
