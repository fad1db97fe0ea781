// SITL speed (issue: SITL flight): the reference mission (takeoff, 3 m forward, 10 s hold,
// land) with the full stack in lockstep on one core, reported as simulated seconds per wall
// second. Target >= 200x. The baseline is the bare dynamics step alone, which bounds what any
// stack on top of it could reach.
#include <chrono>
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
    const auto t0 = std::chrono::steady_clock::now();
    exec.run_until(static_cast<hrt_abstime>(kMissionSeconds * 1e6));
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    simulated += kMissionSeconds;
    modules.stop_all(shell);
    platform::set_executor(nullptr);
    platform::clock_use_realtime();
  }
  state.counters["sim_s_per_wall_s"] = simulated / wall;
}
BENCHMARK(BM_ReferenceMissionFullStack)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_Baseline_DynamicsOnly(benchmark::State &state) {
  double simulated = 0, wall = 0;
  for (auto _ : state) {
    omnindt::sim::VehicleModel model(omnindt::sim::makeReferenceOcta());
    model.reset(model.restingState());
    omnindt::sim::ActuatorCommand cmd;
    for (auto &m : cmd.motors) m = 0.7;
    const auto t0 = std::chrono::steady_clock::now();
    for (int i = 0; i < static_cast<int>(kMissionSeconds * 1000); ++i) model.step(cmd);
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    simulated += kMissionSeconds;
  }
  state.counters["sim_s_per_wall_s"] = simulated / wall;
}
BENCHMARK(BM_Baseline_DynamicsOnly)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

int main(int argc, char **argv) {
  // Ratio = stack speed / dynamics-only speed (how much of the budget the stack uses).
  return bench::run_with_ratios(argc, argv,
                                {{"BM_ReferenceMissionFullStack/iterations:3", "BM_Baseline_DynamicsOnly/iterations:3", 0,
                                  "sim_s_per_wall_s"}});
}
