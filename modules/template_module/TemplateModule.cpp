#include "TemplateModule.hpp"

#include <algorithm>
#include <cmath>

#include "ulog/log.hpp"

namespace omnindt {

TemplateModule::TemplateModule() : WorkItem("template_module", platform::wq_configurations::lp_default) {}

// No new Run() once destruction starts: stop the callbacks, then leave the executor.
TemplateModule::~TemplateModule() {
  local_position_sub_.unregisterCallback();
  Deinit();
}

std::unique_ptr<TemplateModule> TemplateModule::create(platform::Shell &, const platform::Args &args,
                                                       std::string &error) {
  if (args.size() > 2) {
    error = "template_module: start takes no options";
    return nullptr;
  }
  auto module = std::make_unique<TemplateModule>();
  if (!module->local_position_sub_.registerCallback()) {
    error = "template_module: cannot subscribe to vehicle_local_position";
    return nullptr;
  }
  return module;
}

void TemplateModule::Run() {
  if (parameter_update_sub_.updated()) {
    parameter_update_s update;
    parameter_update_sub_.update(&update);
    updateParams();
  }
  vehicle_local_position_s position;
  if (!local_position_sub_.update(&position) || !position.v_xy_valid) {
    return;
  }
  const float speed = std::hypot(position.vx, position.vy);
  if (!std::isfinite(speed)) {
    return;  // a broken estimate is the estimator's to report, not a speed
  }
  max_speed_m_s_ = std::max(max_speed_m_s_, speed);
  const bool above = speed > param_speed_warn_.get();
  if (above && !above_) {
    ++warnings_;
    OMNI_WARN("template_module: horizontal speed %.1f m/s above TPL_SPEED_WARN %.1f m/s",
              static_cast<double>(speed), static_cast<double>(param_speed_warn_.get()));
  }
  above_ = above;
}

void TemplateModule::print_status(std::ostream &out) const {
  out << "highest horizontal speed " << max_speed_m_s_ << " m/s, " << warnings_ << " warnings (TPL_SPEED_WARN "
      << param_speed_warn_.get() << " m/s)\n";
}

}  // namespace omnindt

void register_module_template_module(platform::ModuleRegistry &registry, platform::Shell &shell) {
  registry.add(shell, platform::make_module_info<omnindt::TemplateModule>(
                          "template_module", "the shape of a module to copy: warns above TPL_SPEED_WARN",
                          "template_module start|stop|status"));
}
