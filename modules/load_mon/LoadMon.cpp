// load_mon: publishes the process's CPU load, resident memory and simulation speed (cpuload).
// Its values come from the wall clock and the OS, so cpuload is the one topic that differs
// between two otherwise identical lockstep runs.

#include <ctime>
#include <fstream>
#include <ostream>
#include <unistd.h>

#include "parameters/param.hpp"
#include "platform/module.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/cpuload.hpp"
#include "uorb/topics/parameter_update.hpp"

namespace {

using namespace time_literals;

hrt_abstime processCpuUs() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<hrt_abstime>(ts.tv_sec) * 1000000ULL + static_cast<hrt_abstime>(ts.tv_nsec) / 1000ULL;
}

float residentMib() {
  std::ifstream statm("/proc/self/statm");
  long pages_total = 0, pages_resident = 0;
  if (!(statm >> pages_total >> pages_resident)) return 0.f;
  return static_cast<float>(static_cast<double>(pages_resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / 1048576.0);
}

class LoadMon final : public platform::ModuleBase, public platform::ScheduledWorkItem, public omnindt::ModuleParams {
 public:
  LoadMon() : WorkItem("load_mon", platform::wq_configurations::lp_default) {}

  static std::unique_ptr<LoadMon> create(platform::Shell &, const platform::Args &, std::string &) {
    auto m = std::make_unique<LoadMon>();
    m->start();
    return m;
  }
  platform::WorkItem *work_item() override { return this; }
  void print_status(std::ostream &out) const override {
    out << "load " << last_.load << ", " << last_.ram_usage << " MiB, sim speed " << last_.sim_speed << "x\n";
  }

 private:
  void start() {
    cpu_prev_ = processCpuUs();
    wall_prev_ = platform::wall_time_us();
    sim_prev_ = hrt_absolute_time();
    ScheduleOnInterval(static_cast<hrt_abstime>(static_cast<double>(param_interval_.get()) * 1e6));
  }
  void Run() override {
    parameter_update_s upd;
    if (param_sub_.update(&upd)) {
      updateParams();
      ScheduleOnInterval(static_cast<hrt_abstime>(static_cast<double>(param_interval_.get()) * 1e6));
    }
    const hrt_abstime cpu = processCpuUs(), wall = platform::wall_time_us(), sim = hrt_absolute_time();
    const double dwall = static_cast<double>(wall - wall_prev_);
    cpuload_s msg{};
    msg.timestamp = sim;
    msg.load = dwall > 0 ? static_cast<float>(static_cast<double>(cpu - cpu_prev_) / dwall) : 0.f;
    msg.ram_usage = residentMib();
    msg.sim_speed = dwall > 0 ? static_cast<float>(static_cast<double>(sim - sim_prev_) / dwall) : 0.f;
    pub_.publish(msg);
    last_ = msg;
    cpu_prev_ = cpu;
    wall_prev_ = wall;
    sim_prev_ = sim;
  }

  omnindt::ParamFloat<omnindt::params::LM_INTERVAL> param_interval_{this};
  uORB::SubscriptionInterval param_sub_{ORB_ID(parameter_update), 1_s};
  uORB::Publication<cpuload_s> pub_{ORB_ID(cpuload)};
  cpuload_s last_{};
  hrt_abstime cpu_prev_{0}, wall_prev_{0}, sim_prev_{0};
};

}  // namespace

void register_module_load_mon(platform::ModuleRegistry &registry, platform::Shell &shell) {
  registry.add(shell, platform::make_module_info<LoadMon>("load_mon", "process CPU load, memory and simulation speed", ""));
}
