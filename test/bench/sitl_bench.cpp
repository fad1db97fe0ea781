// SITL speed: the reference mission (takeoff, 3 m forward, 10 s hold, land) flown by the image
// as it boots (rcS: every module, the arm, the gauge and the logger; the airframe; estimator
// feedback), in lockstep, reported as simulated seconds per CPU second of the simulating thread
// (the logger's writer thread is not counted: it overlaps on another core). Target >= 400x.
// The baseline is the bare dynamics step alone, which bounds what any stack on top could reach.
#include <ctime>
#include <filesystem>
#include <sstream>

#include "image/image.hpp"
#include "parameters/param.hpp"
#include "ratio_reporter.hpp"
#include "simulation/VehicleModel.hpp"
#include "sitl/board.hpp"
#include "uorb/DeviceNode.hpp"

namespace {

constexpr double kMissionSeconds = 30.0;

// CPU time of this thread: "on one core" means the speed does not depend on what else the
// machine is doing (wall time on a shared 2-core machine does).
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

// The reference flight (takeoff, 3 m forward, 10 s hold, land) booted as the image boots. With
// the arm: everything rcS starts. Flight stack only: rcS's flight modules (simulator, estimator,
// control, allocation, commander, flight modes, scripted pilot), no arm, gauge or logger: the
// set issue 4's benchmark measured, for comparison over time.
void flyReference(benchmark::State &state, bool whole_image) {
  double simulated = 0, wall = 0;
  const std::string workdir = std::filesystem::temp_directory_path() / "omnindt-sitl-bench";
  for (auto _ : state) {
    uORB::Manager::instance().reset_for_tests();
    omnindt::ParamStore::instance().reset_for_tests();
    std::error_code ec;
    std::filesystem::remove_all(workdir, ec);
    std::ostringstream out;
    omnindt::ImageOptions options;
    options.workdir = workdir;
    options.run_rcs = whole_image;
    {
      omnindt::Image image(omnindt::boards::sitl(), options, out);
      const char *flight_stack =
          "airframe load; simulator start; tilt_allocator start; estimator start; omni_control start; "
          "commander start; flight_mode_manager start; rc_sim start";
      if (image.boot() != 0 || (!whole_image && image.shell().execute(flight_stack, true) != 0) ||
          image.shell().execute("rc_sim play takeoff_fly_hold_land.scenario", true) != 0) {
        state.SkipWithError(out.str().c_str());
        break;
      }
      const double t0 = thread_cpu_s();
      image.lockstep()->run_until(hrt_absolute_time() + static_cast<hrt_abstime>(kMissionSeconds * 1e6));
      wall += thread_cpu_s() - t0;
      simulated += kMissionSeconds;
    }
  }
  std::error_code ec;
  std::filesystem::remove_all(workdir, ec);
  state.counters["sim_s_per_cpu_s"] = simulated / wall;
}

void BM_ReferenceMissionFullStack(benchmark::State &state) { flyReference(state, true); }
void BM_ReferenceMissionFlightStackOnly(benchmark::State &state) { flyReference(state, false); }
BENCHMARK(BM_ReferenceMissionFlightStackOnly)->Unit(benchmark::kMillisecond)->Iterations(3);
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
                                  "sim_s_per_cpu_s"},
                                 {"BM_ReferenceMissionFlightStackOnly/iterations:3", "BM_Baseline_DynamicsOnly/iterations:3", 0,
                                  "sim_s_per_cpu_s"}});
}
