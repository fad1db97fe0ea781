#pragma once
// ndt_mission: the NDT inspection cycle (lib/ndt NdtMission) on the bus, at NDT_RATE_HZ on
// wq:lp_default. In: arm_status, ft_sensor_wrench, thickness_sample, couplant_pump_status,
// vehicle_status, vehicle_odometry, battery_status, manual_control_setpoint (aux1 = the NDT
// switch), vehicle_command (VEHICLE_CMD_DO_NDT). Out: arm_setpoint, couplant_pump,
// ft_sensor_command (tare), ndt_mission_status (on change and at 10 Hz), thickness_measurement,
// vehicle_command_ack, and one JSON line per record in the inspection report.
// Shell: `ndt_mission start [point] | next [point] | abort` publish the same DO_NDT command a
// companion would (handled on the module's own thread); `status` prints the state.
// Sortie mode (issue 12): `ndt_mission sortie <plan.yaml>` reads and checks the inspection plan
// at once (refused with file:line:column), then, on the module's thread, lib/sortie Sortie flies
// it: vehicle_command (arm, takeoff, offboard, land) and offboard_trajectory_setpoint go the way
// a companion's would (commander, flight_mode_manager, the position controller), each point's
// NDT cycle is started here with the point's force (source sortie, point id = plan index), and
// ndt_mission_status carries the progress (point_index of point_count, points_done,
// sortie_phase). At the end the sortie log (<report dir>/sortie_log.json) and the report
// (sortie_report.json / .html) are written beside the records. `ndt_mission sortie abort` goes
// home and lands. The pilot's mode switch wins at any time.
// Plan upload (issue 12, over DDS or any publisher): sortie_plan_chunk pieces are put together by
// lib/sortie PlanAssembler (timeout NDT_PLAN_TMO), read and checked as the shell's plan is (the
// same parsePlan and force limits), and answered on sortie_plan_status (receiving / accepted /
// refused with the reason and the plan's line). An accepted plan is kept only while no sortie is
// flying; vehicle_command DO_NDT NDT_ACTION_SORTIE_START (param2 = its upload id or NaN) flies it
// as `ndt_mission sortie` would, NDT_ACTION_SORTIE_ABORT is `sortie abort`; both acknowledged.
// Limits: the report's fsync (a few ms, once per cycle) runs on wq:lp_default.

#include <memory>
#include <mutex>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "armmod/ArmCommon.hpp"
#include "inspection/ReportWriter.hpp"
#include "ndt/NdtMission.hpp"
#include "sortie/PlanAssembler.hpp"
#include "sortie/Sortie.hpp"
#include "parameters/param.hpp"
#include "platform/module.hpp"
#include "uorb/Publication.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/arm_setpoint.hpp"
#include "uorb/topics/arm_status.hpp"
#include "uorb/topics/battery_status.hpp"
#include "uorb/topics/couplant_pump.hpp"
#include "uorb/topics/ft_sensor_command.hpp"
#include "uorb/topics/ft_sensor_wrench.hpp"
#include "uorb/topics/manual_control_setpoint.hpp"
#include "uorb/topics/ndt_mission_status.hpp"
#include "uorb/topics/offboard_trajectory_setpoint.hpp"
#include "uorb/topics/parameter_update.hpp"
#include "uorb/topics/sortie_plan_chunk.hpp"
#include "uorb/topics/sortie_plan_status.hpp"
#include "uorb/topics/thickness_measurement.hpp"
#include "uorb/topics/thickness_sample.hpp"
#include "uorb/topics/vehicle_command.hpp"
#include "uorb/topics/vehicle_command_ack.hpp"
#include "uorb/topics/vehicle_odometry.hpp"
#include "uorb/topics/vehicle_status.hpp"
#include "uorb/topics/wind.hpp"

namespace omnindt {

using namespace time_literals;

class NdtMissionModule final : public platform::ModuleBase, public platform::ScheduledWorkItem, public ModuleParams {
 public:
  static constexpr uint16_t kShellComponent = 1;  // vehicle_command.source_component of the local shell
  static constexpr hrt_abstime kWindTimeout = 1_s;  // an older wind estimate is unknown to the sortie

  // `report` empty: no inspection report. `ft_to_tool`: the F/T frame's axes in the tool frame.
  NdtMissionModule(std::string report, const Eigen::Matrix3d &ft_to_tool);
  ~NdtMissionModule() override;
  static std::unique_ptr<NdtMissionModule> create(platform::Shell &shell, const platform::Args &args, std::string &error);
  platform::WorkItem *work_item() override { return this; }
  void print_status(std::ostream &out) const override;
  int custom_command(platform::Shell &shell, const platform::Args &args) override;

  const ndt::NdtMission &mission() const { return mission_; }
  const inspection::ReportWriter &report() const { return writer_; }
  const sortie::Sortie &sortie() const { return sortie_; }
  // The report files of the last sortie (empty until one ended).
  const std::string &sortieReportHtml() const { return sortie_html_; }
  uint64_t reportErrors() const { return report_errors_; }

 private:
  struct PendingAck {
    uint32_t command{0};
    uint8_t source_system{0};
    uint16_t source_component{0};
    bool from_external{false};
  };

  void Run() override;
  void updateParams() override;
  ndt::Config buildConfig() const;
  ndt::Input gatherInputs(hrt_abstime now);
  std::vector<ndt::CommandRequest> gatherCommands(hrt_abstime now);
  void publish(const ndt::Output &out, hrt_abstime now);
  void acknowledge(const PendingAck &ack, uint8_t result, int32_t reason, hrt_abstime now);
  void writeRecord(const inspection::MeasurementRecord &record, hrt_abstime now);
  int sortieCommand(platform::Shell &shell, const platform::Args &args);
  void startPendingSortie(hrt_abstime now);
  // The force limits a plan must keep (the shell's and the upload's plans alike), or which point breaks them.
  Status checkPlanForces(const sortie::InspectionPlan &plan) const;
  Status startSortie(const sortie::InspectionPlan &plan, hrt_abstime now);
  // Plan upload: pieces in, the plan read and kept, the sortie's start and abort commands.
  void receivePlanChunks(hrt_abstime now);
  void onUpload(sortie::UploadEvent event);
  void sortieVehicleCommand(const vehicle_command_s &cmd, hrt_abstime now);
  void setPlanStatus(uint32_t upload_id, uint8_t state, uint8_t refusal, const std::string &error);
  void publishPlanStatus(hrt_abstime now);
  sortie::SortieInput sortieInput(hrt_abstime now);
  void applySortie(const sortie::SortieOutput &out, hrt_abstime now, std::vector<ndt::CommandRequest> &commands);
  void finishSortie();
  void sendVehicleCommand(const sortie::VehicleRequest &request, hrt_abstime now);

  ndt::NdtMission mission_;
  inspection::ReportWriter writer_;
  std::string report_path_;
  std::string report_error_;
  uint64_t report_errors_{0};
  Eigen::Matrix3d ft_to_tool_{Eigen::Matrix3d::Identity()};
  std::string config_error_;
  int rate_hz_{50};
  bool scheduled_{false};
  hrt_abstime last_status_publish_{0};
  std::vector<PendingAck> pending_acks_;
  ndt::Input in_{};
  uint64_t records_{0};

  // Sortie mode. The shell hands a checked plan (or an abort) to the module's thread.
  std::mutex sortie_mutex_;
  std::optional<sortie::InspectionPlan> pending_plan_;
  bool pending_abort_{false};
  sortie::Sortie sortie_;
  std::optional<sortie::SortieInput::CycleEnd> sortie_cycle_end_;
  std::optional<std::string> sortie_refused_;
  double sortie_force_{NAN};  // F_D of the sortie's point (NaN: NDT_FD)
  arm::Pose home_tool_{arm::Pose::Identity()};  // the tool at the home joint angles, arm base frame
  uint8_t nav_state_{0};
  bool sortie_status_changed_{false};
  std::string sortie_html_, sortie_json_, sortie_log_path_;

  // Plan upload.
  sortie::PlanAssembler assembler_;
  std::optional<sortie::InspectionPlan> uploaded_plan_;  // accepted, not flown yet
  uint32_t uploaded_id_{0};
  std::vector<vehicle_command_s> sortie_commands_;  // DO_NDT SORTIE_START / SORTIE_ABORT of this run
  sortie_plan_status_s plan_status_{};
  bool plan_status_changed_{false};
  hrt_abstime last_plan_status_{0};
  mutable std::mutex plan_status_mutex_;
  sortie_plan_status_s plan_status_shown_{};  // for `ndt_mission status` on the shell's thread

  uORB::Subscription arm_status_sub_{ORB_ID(arm_status)};
  uORB::Subscription wrench_sub_{ORB_ID(ft_sensor_wrench)};
  uORB::Subscription thickness_sub_{ORB_ID(thickness_sample)};
  uORB::Subscription pump_status_sub_{ORB_ID(couplant_pump_status)};
  uORB::Subscription vehicle_status_sub_{ORB_ID(vehicle_status)};
  uORB::Subscription odometry_sub_{ORB_ID(vehicle_odometry)};
  uORB::Subscription battery_sub_{ORB_ID(battery_status)};
  uORB::Subscription wind_sub_{ORB_ID(wind)};  // the sortie's wind limit (wind_estimator)
  uORB::Subscription manual_sub_{ORB_ID(manual_control_setpoint)};
  uORB::Subscription command_sub_{ORB_ID(vehicle_command)};
  uORB::Subscription plan_chunk_sub_{ORB_ID(sortie_plan_chunk)};
  uORB::SubscriptionInterval parameter_update_sub_{ORB_ID(parameter_update), 100_ms};
  uORB::Publication<arm_setpoint_s> arm_setpoint_pub_{ORB_ID(arm_setpoint)};
  uORB::Publication<couplant_pump_s> pump_pub_{ORB_ID(couplant_pump)};
  uORB::Publication<ft_sensor_command_s> ft_command_pub_{ORB_ID(ft_sensor_command)};
  uORB::Publication<ndt_mission_status_s> status_pub_{ORB_ID(ndt_mission_status)};
  uORB::Publication<thickness_measurement_s> measurement_pub_{ORB_ID(thickness_measurement)};
  uORB::Publication<vehicle_command_ack_s> ack_pub_{ORB_ID(vehicle_command_ack)};
  uORB::Publication<vehicle_command_s> command_pub_{ORB_ID(vehicle_command)};  // shell commands, the sortie's requests
  uORB::Publication<offboard_trajectory_setpoint_s> offboard_pub_{ORB_ID(offboard_trajectory_setpoint)};
  uORB::Publication<sortie_plan_status_s> plan_status_pub_{ORB_ID(sortie_plan_status)};

  ParamInt<params::NDT_RATE_HZ> param_rate_{this};
  ParamFloat<params::NDT_FD> param_fd_{this};
  ParamFloat<params::NDT_F_TOUCH> param_f_touch_{this};
  ParamFloat<params::NDT_F_RATE> param_f_rate_{this};
  ParamFloat<params::NDT_F_TOL> param_f_tol_{this};
  ParamFloat<params::NDT_F_MAX> param_f_max_{this};
  ParamFloat<params::NDT_F_LOSS> param_f_loss_{this};
  ParamFloat<params::NDT_LOSS_T> param_loss_t_{this};
  ParamFloat<params::NDT_F_FREE> param_f_free_{this};
  ParamFloat<params::NDT_POS_TOL> param_pos_tol_{this};
  ParamFloat<params::NDT_RETR_TMO> param_retr_tmo_{this};
  ParamFloat<params::NDT_STALE_T> param_stale_t_{this};
  ParamFloat<params::NDT_HOME_TMO> param_home_tmo_{this};
  ParamFloat<params::NDT_STILL_V> param_still_v_{this};
  ParamFloat<params::NDT_SETTLE_T> param_settle_t_{this};
  ParamFloat<params::NDT_PRIME_T> param_prime_t_{this};
  ParamFloat<params::NDT_PUMP_TMO> param_pump_tmo_{this};
  ParamInt<params::NDT_TARE_TRIES> param_tare_tries_{this};
  ParamFloat<params::NDT_TARE_TMO> param_tare_tmo_{this};
  ParamFloat<params::NDT_TOUCH_T> param_touch_t_{this};
  ParamFloat<params::NDT_APPR_TMO> param_appr_tmo_{this};
  ParamFloat<params::NDT_APPR_DIST> param_appr_dist_{this};
  ParamFloat<params::NDT_SEAT_T> param_seat_t_{this};
  ParamFloat<params::NDT_CONT_TMO> param_cont_tmo_{this};
  ParamInt<params::NDT_MEAS_N> param_meas_n_{this};
  ParamFloat<params::NDT_MEAS_WIN> param_meas_win_{this};
  ParamFloat<params::NDT_F_SETTLE> param_f_settle_{this};
  ParamFloat<params::NDT_F_SETTLE_T> param_f_settle_t_{this};
  ParamFloat<params::NDT_MEAS_TOL> param_meas_tol_{this};
  ParamInt<params::NDT_ECHO_MIN> param_echo_min_{this};
  ParamFloat<params::NDT_MEAS_TMO> param_meas_tmo_{this};
  ParamInt<params::NDT_RESEATS> param_reseats_{this};
  ParamFloat<params::NDT_RESEAT_DF> param_reseat_df_{this};
  ParamFloat<params::NDT_DRIFT_MAX> param_drift_max_{this};
  ParamFloat<params::NDT_BAT_MIN> param_bat_min_{this};
  ParamInt<params::NDT_BAT_WARN> param_bat_warn_{this};
  ParamFloat<params::NDT_HOLD_T> param_hold_t_{this};
  ParamBool<params::NDT_REQ_FLY> param_req_fly_{this};
  ParamFloat<params::NDT_HOVER_V> param_hover_v_{this};
  ParamFloat<params::NDT_PT_RAD> param_pt_rad_{this};
  ParamBool<params::NDT_REPORT_EN> param_report_en_{this};
  ParamFloat<params::NDT_PLAN_TMO> param_plan_tmo_{this};
  ParamFloat<params::NDT_LULL_WIND> param_lull_wind_{this};
  ParamFloat<params::NDT_LULL_WAIT> param_lull_wait_{this};
  ParamInt<params::NDT_DEFER_MAX> param_defer_max_{this};
  // The arm's mounting pose (the vehicle description's VEH_ARM_*): tip and probe poses in NED.
  armmod::ArmGeometryParams arm_geometry_{this};
  ParamFloat<params::ARM_F_CONTACT> param_arm_f_contact_{this};  // the arm's contact flag threshold
  ParamFloat<params::ARM_FD> param_arm_fd_{this};                // the arm's clamp on the force command
};

}  // namespace omnindt
