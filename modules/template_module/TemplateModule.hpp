#pragma once
// template_module: the shape of a module, to copy (README "How to add a module"). It runs on
// each vehicle_local_position, keeps the highest horizontal speed seen and warns when the speed
// rises above TPL_SPEED_WARN. A real module keeps its law in a library under lib/ and stays
// this thin: subscribe, call the library, publish, own its parameters.

#include <memory>
#include <ostream>
#include <string>

#include "parameters/param.hpp"
#include "platform/module.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/SubscriptionCallback.hpp"
#include "uorb/topics/parameter_update.hpp"
#include "uorb/topics/vehicle_local_position.hpp"

namespace omnindt {

using namespace time_literals;

class TemplateModule final : public platform::ModuleBase, public platform::WorkItem, public ModuleParams {
 public:
  TemplateModule();
  ~TemplateModule() override;
  static std::unique_ptr<TemplateModule> create(platform::Shell &shell, const platform::Args &args,
                                                std::string &error);
  platform::WorkItem *work_item() override { return this; }
  void print_status(std::ostream &out) const override;

  float maxSpeed() const { return max_speed_m_s_; }
  int warnings() const { return warnings_; }

 private:
  void Run() override;

  uORB::SubscriptionCallbackWorkItem local_position_sub_{this, ORB_ID(vehicle_local_position)};
  uORB::SubscriptionInterval parameter_update_sub_{ORB_ID(parameter_update), 1_s};
  ParamFloat<params::TPL_SPEED_WARN> param_speed_warn_{this};

  float max_speed_m_s_{0.f};
  bool above_{false};
  int warnings_{0};
};

}  // namespace omnindt
