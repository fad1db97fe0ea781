#include "NdtMissionModule.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "arm/ArmModel.hpp"
#include "platform/romfs.hpp"
#include "sortie/SortieReport.hpp"
#include "ulog/log.hpp"


namespace omnindt {

using namespace time_literals;

// The library's enums carry the message constants' values.
static_assert(static_cast<uint8_t>(ndt::Phase::Abort) == ndt_mission_status_s::PHASE_ABORT);
static_assert(static_cast<uint8_t>(ndt::Phase::Measure) == ndt_mission_status_s::PHASE_MEASURE);
static_assert(static_cast<uint8_t>(ndt::Reason::NoContact) == ndt_mission_status_s::REASON_NO_CONTACT);
static_assert(static_cast<uint8_t>(ndt::Reason::NotFlying) == ndt_mission_status_s::REASON_NOT_FLYING);
static_assert(static_cast<uint8_t>(ndt::Reason::ArmFault) == ndt_mission_status_s::REASON_ARM_FAULT);
static_assert(static_cast<uint8_t>(ndt::Source::Sortie) == ndt_mission_status_s::SOURCE_SORTIE);
static_assert(static_cast<uint8_t>(ndt::ArmMode::Hold) == arm_setpoint_s::MODE_HOLD);
static_assert(static_cast<uint8_t>(ndt::ArmMode::Retract) == arm_setpoint_s::MODE_RETRACT);
static_assert(static_cast<uint8_t>(ndt::ArmHoldReason::Other) == arm_status_s::HOLD_OTHER);
static_assert(static_cast<uint8_t>(ndt::TareState::RefusedNoisy) == ft_sensor_wrench_s::TARE_REFUSED_NOISY);
static_assert(static_cast<uint8_t>(sortie::SortiePhase::PilotControl) == ndt_mission_status_s::SORTIE_PILOT);
static_assert(static_cast<uint8_t>(sortie::SortiePhase::Measure) == ndt_mission_status_s::SORTIE_MEASURE);
static_assert(vehicle_command_s::NDT_ACTION_START == 1 && vehicle_command_s::NDT_ACTION_NEXT == 2 &&
              vehicle_command_s::NDT_ACTION_ABORT == 3);
static_assert(sortie_plan_status_s::NDT_ACTION_SORTIE_START == 4 && sortie_plan_status_s::NDT_ACTION_SORTIE_ABORT == 5);
static_assert(static_cast<uint8_t>(sortie::UploadRefusal::BadChunk) == sortie_plan_status_s::REFUSAL_BAD_CHUNK);
static_assert(static_cast<uint8_t>(sortie::UploadRefusal::Oversize) == sortie_plan_status_s::REFUSAL_OVERSIZE);
static_assert(static_cast<uint8_t>(sortie::UploadRefusal::Timeout) == sortie_plan_status_s::REFUSAL_TIMEOUT);
static_assert(static_cast<uint8_t>(sortie::UploadRefusal::Crc) == sortie_plan_status_s::REFUSAL_CRC);
static_assert(static_cast<uint8_t>(sortie::UploadRefusal::Replaced) == sortie_plan_status_s::REFUSAL_REPLACED);
static_assert(sortie_plan_chunk_s::DATA_SIZE == sizeof(sortie_plan_chunk_s::data));

namespace {

constexpr hrt_abstime kStatusInterval = 100_ms;  // 10 Hz besides every change
constexpr int kCommandsPerRun = 8;
constexpr uint16_t kSortieComponent = 2;  // vehicle_command.source_component of the sortie's requests
constexpr uint32_t kNoAck = 0xffffffffu;  // a command request nobody acknowledges (the sortie's own)
constexpr hrt_abstime kPlanStatusInterval = 1_s;  // sortie_plan_status besides every change
constexpr int kPlanChunksPerRun = 32;            // the topic's queue

sortie::PlanAssemblerLimits planLimits() {
  sortie::PlanAssemblerLimits l;
  l.chunk_size = sortie_plan_chunk_s::DATA_SIZE;
  l.max_total_size = sortie_plan_chunk_s::MAX_TOTAL_SIZE;
  return l;
}

template <size_t N>
void putText(const std::string &text, char (&out)[N]) {
  const size_t n = std::min(text.size(), N - 1);
  std::memcpy(out, text.data(), n);
  std::memset(out + n, 0, N - n);
}

Eigen::Vector3d vec3(const float v[3]) {
  return {static_cast<double>(v[0]), static_cast<double>(v[1]), static_cast<double>(v[2])};
}
Eigen::Quaterniond quat(const float q[4]) {
  return {static_cast<double>(q[0]), static_cast<double>(q[1]), static_cast<double>(q[2]), static_cast<double>(q[3])};
}
void put(const Eigen::Vector3d &v, float out[3]) {
  for (int k = 0; k < 3; ++k) out[k] = static_cast<float>(v[k]);
}
template <size_t N>
void put(const std::array<double, N> &a, float *out) {
  for (size_t k = 0; k < N; ++k) out[k] = static_cast<float>(a[k]);
}

}  // namespace

NdtMissionModule::NdtMissionModule(std::string report, const Eigen::Matrix3d &ft_to_tool)
    : WorkItem("ndt_mission", platform::wq_configurations::lp_default),
      report_path_(std::move(report)),
      ft_to_tool_(ft_to_tool),
      assembler_(planLimits()) {
  updateParams();
}

NdtMissionModule::~NdtMissionModule() { Deinit(); }

std::unique_ptr<NdtMissionModule> NdtMissionModule::create(platform::Shell &, const platform::Args &args, std::string &error) {
  // Default report: <workdir>/inspection/report.jsonl (the image puts parameters.txt in the workdir).
  std::string report;
  const std::string param_file = ParamStore::instance().default_file();
  if (!param_file.empty()) {
    report = (std::filesystem::path(param_file).parent_path() / "inspection" / "report.jsonl").string();
  }
  std::string urdf = platform::romfs_path(armmod::kDefaultUrdf);
  for (size_t i = 2; i < args.size(); ++i) {
    const bool value = i + 1 < args.size();
    if (args[i] == "-r" && value) {
      report = args[++i];
    } else if (args[i] == "-u" && value) {
      urdf = args[++i];
    } else {
      error = "unknown option '" + args[i] + "' (usage: start [-r <report.jsonl>] [-u <urdf>])";
      return nullptr;
    }
  }
  auto model = arm::ArmModel::fromFile(urdf);
  if (!model) {
    error = "ndt_mission: " + model.error();
    return nullptr;
  }
  // The F/T frame's axes in the tool frame (fixed joints between them: any joint angles do).
  const arm::JointVector q = arm::JointVector::Zero();
  const Eigen::Matrix3d ft_to_tool = model.value().toolPose(q).linear().transpose() * model.value().ftPose(q).linear();
  auto module = std::make_unique<NdtMissionModule>(report, ft_to_tool);
  module->home_tool_ = model.value().toolPose(module->arm_geometry_.home());
  if (!module->config_error_.empty()) {
    error = "ndt_mission: parameters invalid: " + module->config_error_;
    return nullptr;
  }
  module->rate_hz_ = module->param_rate_.get();
  module->ScheduleOnInterval(static_cast<hrt_abstime>(1e6 / module->rate_hz_));
  module->scheduled_ = true;
  return module;
}

ndt::Config NdtMissionModule::buildConfig() const {
  auto d = [](float v) { return static_cast<double>(v); };
  ndt::Config c;
  c.stale_timeout_s = d(param_stale_t_.get());
  c.home_timeout_s = d(param_home_tmo_.get());
  c.still_speed_m_s = d(param_still_v_.get());
  c.settle_time_s = d(param_settle_t_.get());
  c.prime_duration_s = d(param_prime_t_.get());
  c.pump_timeout_s = d(param_pump_tmo_.get());
  c.tare_tries = param_tare_tries_.get();
  c.tare_timeout_s = d(param_tare_tmo_.get());
  c.touch_force_n = d(param_f_touch_.get());
  c.touch_time_s = d(param_touch_t_.get());
  c.approach_timeout_s = d(param_appr_tmo_.get());
  c.approach_distance_m = d(param_appr_dist_.get());
  c.force_setpoint_n = d(param_fd_.get());
  c.force_rate_n_s = d(param_f_rate_.get());
  c.force_tolerance_n = d(param_f_tol_.get());
  c.seat_time_s = d(param_seat_t_.get());
  c.contact_timeout_s = d(param_cont_tmo_.get());
  c.samples_required = param_meas_n_.get();
  c.window_s = d(param_meas_win_.get());
  c.settled_band_n = d(param_f_settle_.get());
  c.settled_wait_s = d(param_f_settle_t_.get());
  c.thickness_tolerance_mm = d(param_meas_tol_.get());
  c.min_echoes = param_echo_min_.get();
  c.measure_timeout_s = d(param_meas_tmo_.get());
  c.reseats = param_reseats_.get();
  c.reseat_drop_n = d(param_reseat_df_.get());
  c.free_force_n = d(param_f_free_.get());
  c.position_tolerance_m = d(param_pos_tol_.get());
  c.retract_timeout_s = d(param_retr_tmo_.get());
  c.force_max_n = d(param_f_max_.get());
  c.loss_force_n = d(param_f_loss_.get());
  c.loss_time_s = d(param_loss_t_.get());
  c.drift_max_m = d(param_drift_max_.get());
  c.battery_min = d(param_bat_min_.get());
  c.battery_warning = param_bat_warn_.get();
  c.arm_hold_time_s = d(param_hold_t_.get());
  c.require_flying = param_req_fly_.get();
  c.hover_speed_m_s = d(param_hover_v_.get());
  c.point_radius_m = d(param_pt_rad_.get());
  if (std::isfinite(sortie_force_)) c.force_setpoint_n = sortie_force_;
  const arm::Pose mount = arm_geometry_.mount();
  c.mount_translation_m = mount.translation();
  c.mount_rotation = mount.linear();
  c.ft_to_tool = ft_to_tool_;
  return c;
}

void NdtMissionModule::updateParams() {
  ModuleParams::updateParams();
  config_error_ = mission_.setConfig(buildConfig()).error();  // empty once a set is accepted
  if (!config_error_.empty()) {
    OMNI_WARN("ndt_mission: parameters refused (%s); keeping the previous ones", config_error_.c_str());
  }
  if (param_f_touch_.get() <= param_arm_f_contact_.get()) {
    OMNI_WARN("ndt_mission: NDT_F_TOUCH %.2f N <= ARM_F_CONTACT %.2f N: the arm may never flag contact",
              static_cast<double>(param_f_touch_.get()), static_cast<double>(param_arm_f_contact_.get()));
  }
  if (param_fd_.get() > param_arm_fd_.get()) {
    OMNI_WARN("ndt_mission: NDT_FD %.2f N > ARM_FD %.2f N: the arm clamps the force, seating may time out",
              static_cast<double>(param_fd_.get()), static_cast<double>(param_arm_fd_.get()));
  }
  assembler_.setTimeout(static_cast<uint64_t>(static_cast<double>(param_plan_tmo_.get()) * 1e6));
  if (rate_hz_ != param_rate_.get() && scheduled_) {
    rate_hz_ = param_rate_.get();
    ScheduleOnInterval(static_cast<hrt_abstime>(1e6 / rate_hz_));
  }
  if (!param_report_en_.get()) {
    writer_.close();
  } else if (!writer_.isOpen() && !report_path_.empty()) {
    report_error_ = writer_.open(report_path_).error();
    if (!report_error_.empty()) {
      OMNI_ERR("ndt_mission: inspection report unavailable: %s", report_error_.c_str());
    } else if (writer_.tornBytesRemoved() > 0) {
      OMNI_WARN("ndt_mission: report %s: cut a torn last record (%llu bytes)", report_path_.c_str(),
                static_cast<unsigned long long>(writer_.tornBytesRemoved()));
    }
  }
}

void NdtMissionModule::Run() {
  if (parameter_update_sub_.updated()) {
    parameter_update_s u;
    parameter_update_sub_.update(&u);
    updateParams();
  }
  const hrt_abstime now = hrt_absolute_time();
  const ndt::Input &in = gatherInputs(now);
  std::vector<ndt::CommandRequest> commands = gatherCommands(now);
  startPendingSortie(now);
  receivePlanChunks(now);
  for (const vehicle_command_s &cmd : std::exchange(sortie_commands_, {})) sortieVehicleCommand(cmd, now);
  if (sortie_.active()) applySortie(sortie_.step(sortieInput(now)), now, commands);
  const ndt::Output out = mission_.step(in, commands);
  for (const ndt::CommandResult &r : out.results) {
    if (r.source == ndt::Source::Sortie && r.action == ndt::Action::Start && !r.accepted) sortie_refused_ = r.message;
  }
  if (out.record && out.record->source == ndt::toString(ndt::Source::Sortie)) {
    sortie_cycle_end_ = sortie::SortieInput::CycleEnd{
        out.record->ok, ndt::toString(static_cast<ndt::Reason>(out.record->reason_code))};
  }
  publish(out, now);
  publishPlanStatus(now);
}

// ---- Sortie mode

void NdtMissionModule::startPendingSortie(hrt_abstime now) {
  std::optional<sortie::InspectionPlan> plan;
  bool abort = false;
  {
    std::lock_guard<std::mutex> lock(sortie_mutex_);
    plan.swap(pending_plan_);
    abort = std::exchange(pending_abort_, false);
  }
  if (abort) {
    if (sortie_.active()) {
      OMNI_WARN("ndt_mission: sortie abort: home and land");
      sortie_.abort();
    } else {
      OMNI_WARN("ndt_mission: sortie abort: no sortie under way");
    }
  }
  if (plan) (void)startSortie(*plan, now);  // a refusal is in the log
}

Status NdtMissionModule::checkPlanForces(const sortie::InspectionPlan &plan) const {
  // The arm clamps arm_setpoint.force to ARM_FD: a point asking for more could never seat.
  for (const sortie::PlanPoint &p : plan.points) {
    if (p.force_n > static_cast<double>(param_arm_fd_.get()) + 1e-6 || p.force_n > static_cast<double>(param_f_max_.get())) {
      char line[256];
      std::snprintf(line, sizeof line, "%s:%d: point %s: force %.2f N above ARM_FD %.2f N or NDT_F_MAX %.2f N",
                    plan.source.c_str(), p.line, p.id.c_str(), p.force_n, static_cast<double>(param_arm_fd_.get()),
                    static_cast<double>(param_f_max_.get()));
      return Status::failure(line);
    }
  }
  return Status::success();
}

Status NdtMissionModule::startSortie(const sortie::InspectionPlan &plan, hrt_abstime now) {
  if (const Status forces = checkPlanForces(plan); !forces) {
    OMNI_ERR("ndt_mission: sortie refused: %s", forces.error().c_str());
    return forces;
  }
  sortie::SortieConfig c;
  const arm::Pose mount = arm_geometry_.mount();
  c.tip_home_body_m = mount * home_tool_.translation();
  const Eigen::Vector3d probe = mount.linear() * home_tool_.linear().col(0);
  c.probe_yaw_rad = std::atan2(probe.y(), probe.x());
  c.lull_wind_m_s = static_cast<double>(param_lull_wind_.get());
  c.lull_wait_s = static_cast<double>(param_lull_wait_.get());
  c.defer_max = param_defer_max_.get();
  const Status started = sortie_.start(plan, c, sortieInput(now), inspection::utcNow());
  if (!started) {
    OMNI_ERR("ndt_mission: sortie refused: %s", started.error().c_str());
    return started;
  }
  sortie_status_changed_ = true;
  sortie_html_.clear();
  sortie_json_.clear();
  OMNI_INFO("ndt_mission: sortie of %s: %zu points, tip at home %.2f %.2f %.2f m in the body", plan.source.c_str(),
            plan.points.size(), c.tip_home_body_m.x(), c.tip_home_body_m.y(), c.tip_home_body_m.z());
  return Status::success();
}

// ---- Plan upload

void NdtMissionModule::receivePlanChunks(hrt_abstime now) {
  sortie_plan_chunk_s c;
  for (int i = 0; i < kPlanChunksPerRun && plan_chunk_sub_.update(&c); ++i) {
    sortie::PlanChunk chunk;
    chunk.upload_id = c.upload_id;
    chunk.index = c.chunk_index;
    chunk.count = c.chunk_count;
    chunk.total_size = c.total_size;
    chunk.crc32 = c.crc32;
    // A local publisher is not checked by the bridge: never read past the array.
    chunk.data = std::string_view(reinterpret_cast<const char *>(c.data),
                                  std::min<size_t>(c.length, sortie_plan_chunk_s::DATA_SIZE));
    for (sortie::UploadEvent &e : assembler_.add(chunk, now)) onUpload(std::move(e));
  }
  if (auto e = assembler_.poll(now)) onUpload(std::move(*e));
}

void NdtMissionModule::onUpload(sortie::UploadEvent e) {
  using S = sortie_plan_status_s;
  if (e.state == sortie::UploadState::Receiving) {
    setPlanStatus(e.upload_id, S::STATE_RECEIVING, S::REFUSAL_NONE, "");
    return;
  }
  if (e.state == sortie::UploadState::Refused) {
    OMNI_WARN("ndt_mission: plan upload %u refused (%s): %s", e.upload_id, sortie::toString(e.refusal), e.message.c_str());
    setPlanStatus(e.upload_id, S::STATE_REFUSED, static_cast<uint8_t>(e.refusal), e.message);
    return;
  }
  // Complete: read and checked exactly as the shell's file (parsePlan, the force limits).
  const std::string name = "upload " + std::to_string(e.upload_id);
  auto plan = sortie::parsePlan(e.text, name);
  const Status checked = plan ? checkPlanForces(plan.value()) : Status::failure(plan.error());
  if (!checked) {
    OMNI_ERR("ndt_mission: plan upload refused: %s", checked.error().c_str());
    setPlanStatus(e.upload_id, S::STATE_REFUSED, S::REFUSAL_INVALID, checked.error());
    return;
  }
  if (sortie_.active()) {
    const std::string error = std::string("a sortie is flying (") + sortie::toString(sortie_.phase()) +
            "): a plan is accepted between sorties only";
    OMNI_WARN("ndt_mission: plan upload %u refused: %s", e.upload_id, error.c_str());
    setPlanStatus(e.upload_id, S::STATE_REFUSED, S::REFUSAL_BUSY, error);
    return;
  }
  uploaded_plan_ = std::move(plan.value());
  uploaded_id_ = e.upload_id;
  OMNI_INFO("ndt_mission: plan upload %u accepted: '%s', %zu points", e.upload_id, uploaded_plan_->name.c_str(),
            uploaded_plan_->points.size());
  setPlanStatus(e.upload_id, S::STATE_ACCEPTED, S::REFUSAL_NONE, "");
}

void NdtMissionModule::sortieVehicleCommand(const vehicle_command_s &cmd, hrt_abstime now) {
  using S = sortie_plan_status_s;
  const PendingAck ack{cmd.command, cmd.source_system, cmd.source_component, cmd.from_external};
  auto answer = [&](bool ok, uint8_t refusal, const std::string &why) {
    acknowledge(ack, ok ? vehicle_command_ack_s::VEHICLE_CMD_RESULT_ACCEPTED : vehicle_command_ack_s::VEHICLE_CMD_RESULT_DENIED,
                refusal, now);
    if (!ok) OMNI_WARN("ndt_mission: sortie %s refused: %s", cmd.param1 == S::NDT_ACTION_SORTIE_START ? "start" : "abort",
                       why.c_str());
  };
  if (std::lround(cmd.param1) == S::NDT_ACTION_SORTIE_ABORT) {
    if (!sortie_.active()) return answer(false, S::REFUSAL_NONE, "no sortie under way");
    OMNI_WARN("ndt_mission: sortie abort (command): home and land");
    sortie_.abort();
    return answer(true, S::REFUSAL_NONE, "");
  }
  const bool any = !std::isfinite(cmd.param2);
  const uint32_t id = any ? uploaded_id_ : static_cast<uint32_t>(std::lround(cmd.param2));
  if (sortie_.active()) {
    return answer(false, S::REFUSAL_BUSY, std::string("a sortie is flying (") + sortie::toString(sortie_.phase()) + ")");
  }
  if (!uploaded_plan_ || id != uploaded_id_) {
    return answer(false, S::REFUSAL_NOT_ACCEPTED,
                  uploaded_plan_ ? "upload " + std::to_string(id) + " is not the accepted plan (" +
                                       std::to_string(uploaded_id_) + " is)"
                                 : std::string("no accepted plan"));
  }
  const Status started = startSortie(*uploaded_plan_, now);
  if (!started) {
    setPlanStatus(uploaded_id_, S::STATE_ACCEPTED, S::REFUSAL_START_FAILED, started.error());
    return answer(false, S::REFUSAL_START_FAILED, started.error());
  }
  uploaded_plan_.reset();  // flying: a new upload is needed for the next sortie
  setPlanStatus(uploaded_id_, S::STATE_STARTED, S::REFUSAL_NONE, "");
  answer(true, S::REFUSAL_NONE, "");
}

void NdtMissionModule::setPlanStatus(uint32_t upload_id, uint8_t state, uint8_t refusal, const std::string &error) {
  sortie_plan_status_s &s = plan_status_;
  s.upload_id = upload_id;
  s.state = state;
  s.refusal = refusal;
  const bool current = upload_id == assembler_.uploadId();  // (not for a replaced upload's last word)
  s.chunks_received = static_cast<uint16_t>(current ? assembler_.chunksReceived() : 0);
  s.chunk_count = static_cast<uint16_t>(current ? assembler_.chunkCount() : 0);
  s.first_missing = static_cast<uint16_t>(current ? assembler_.firstMissing() : 0);
  const bool plan = uploaded_plan_ && upload_id == uploaded_id_;
  const sortie::InspectionPlan *p = plan ? &*uploaded_plan_ : (state == sortie_plan_status_s::STATE_STARTED ? &sortie_.plan() : nullptr);
  s.point_count = static_cast<uint16_t>(p != nullptr ? p->points.size() : 0);
  putText(p != nullptr ? p->name : std::string(), s.name);
  putText(error, s.error);
  plan_status_changed_ = true;
  // A replaced upload's refusal and the new upload's first status come in one run: both go out.
  if (state == sortie_plan_status_s::STATE_REFUSED) publishPlanStatus(hrt_absolute_time());
}

void NdtMissionModule::publishPlanStatus(hrt_abstime now) {
  if (plan_status_.upload_id == 0 && !plan_status_changed_) return;  // nothing uploaded yet
  if (!plan_status_changed_ && now - last_plan_status_ < kPlanStatusInterval) return;
  plan_status_.timestamp = now;
  plan_status_pub_.publish(plan_status_);
  {
    std::lock_guard<std::mutex> lock(plan_status_mutex_);
    plan_status_shown_ = plan_status_;
  }
  plan_status_changed_ = false;
  last_plan_status_ = now;
}

sortie::SortieInput NdtMissionModule::sortieInput(hrt_abstime now) {
  const ndt::VehicleInput &v = in_.vehicle;
  sortie::SortieInput s;
  s.now_us = now;
  s.armed = v.armed;
  s.landed = v.landed;
  switch (nav_state_) {
    case vehicle_status_s::NAVIGATION_STATE_POSCTL: s.nav = sortie::NavMode::Position; break;
    case vehicle_status_s::NAVIGATION_STATE_AUTO_LOITER: s.nav = sortie::NavMode::Hold; break;
    case vehicle_status_s::NAVIGATION_STATE_OFFBOARD: s.nav = sortie::NavMode::Offboard; break;
    case vehicle_status_s::NAVIGATION_STATE_AUTO_TAKEOFF: s.nav = sortie::NavMode::Takeoff; break;
    case vehicle_status_s::NAVIGATION_STATE_AUTO_LAND: s.nav = sortie::NavMode::Land; break;
    case vehicle_status_s::NAVIGATION_STATE_DESCEND: s.nav = sortie::NavMode::Descend; break;
    default: s.nav = sortie::NavMode::Other; break;
  }
  const bool fresh = v.pose_received_us != 0 && now - v.pose_received_us < 200_ms;
  s.pose_valid = fresh && v.position.allFinite() && v.velocity.allFinite() && v.attitude.coeffs().allFinite();
  s.position = v.position;
  s.velocity = v.velocity;
  const Eigen::Quaterniond q = v.attitude.normalized();
  s.yaw_rad = std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
  const bool battery = v.battery_received_us != 0 && now - v.battery_received_us < 2_s;
  s.battery = battery ? v.battery_remaining : std::nan("");
  s.battery_warning = battery ? v.battery_warning : 0;
  // The wind estimate, when there is a fresh one (on the ground it is the last one from the air).
  wind_s w{};
  if (wind_sub_.copy(&w) && w.source == wind_s::SOURCE_DRAG && w.timestamp != 0 && now - w.timestamp < kWindTimeout) {
    const double speed = std::hypot(static_cast<double>(w.windspeed_north), static_cast<double>(w.windspeed_east));
    s.wind_m_s = std::isfinite(speed) ? speed : std::nan("");
  }
  s.ndt_active = mission_.status().active;
  s.cycle_ended = std::exchange(sortie_cycle_end_, std::nullopt);
  s.start_refused = std::exchange(sortie_refused_, std::nullopt);
  return s;
}

void NdtMissionModule::sendVehicleCommand(const sortie::VehicleRequest &r, hrt_abstime now) {
  vehicle_command_s cmd{};
  cmd.timestamp = now;
  cmd.param7 = NAN;
  cmd.source_component = kSortieComponent;
  switch (r.kind) {
    case sortie::VehicleRequest::Kind::Arm:
      cmd.command = vehicle_command_s::VEHICLE_CMD_COMPONENT_ARM_DISARM;
      cmd.param1 = 1.f;
      break;
    case sortie::VehicleRequest::Kind::Takeoff:
      cmd.command = vehicle_command_s::VEHICLE_CMD_NAV_TAKEOFF;
      cmd.param7 = static_cast<float>(r.altitude_m);
      break;
    case sortie::VehicleRequest::Kind::Offboard:
      cmd.command = vehicle_command_s::VEHICLE_CMD_DO_SET_MODE;
      cmd.param1 = 1.f;
      cmd.param2 = 6.f;  // PX4 custom main mode OFFBOARD
      break;
    case sortie::VehicleRequest::Kind::Hold:
      cmd.command = vehicle_command_s::VEHICLE_CMD_DO_SET_MODE;
      cmd.param1 = 1.f;
      cmd.param2 = 4.f;  // AUTO
      cmd.param3 = 3.f;  // LOITER
      break;
    case sortie::VehicleRequest::Kind::Land:
      cmd.command = vehicle_command_s::VEHICLE_CMD_NAV_LAND;
      break;
  }
  command_pub_.publish(cmd);
}

void NdtMissionModule::applySortie(const sortie::SortieOutput &out, hrt_abstime now, std::vector<ndt::CommandRequest> &commands) {
  if (out.setpoint_valid) {
    offboard_trajectory_setpoint_s sp{};
    sp.timestamp = now;
    put(out.setpoint.position, sp.position);
    put(out.setpoint.velocity, sp.velocity);
    put(out.setpoint.acceleration, sp.acceleration);
    for (float &j : sp.jerk) j = NAN;
    sp.yaw = static_cast<float>(out.setpoint.yaw_rad);
    sp.yawspeed = static_cast<float>(out.setpoint.yawspeed_rad_s);
    offboard_pub_.publish(sp);
  }
  for (const sortie::VehicleRequest &r : out.vehicle) sendVehicleCommand(r, now);
  if (out.ndt) {
    ndt::CommandRequest r;
    r.source = ndt::Source::Sortie;
    r.tag = kNoAck;
    r.point_id = out.ndt->point;
    if (out.ndt->kind == sortie::NdtRequest::Kind::Start) {
      r.action = ndt::Action::Start;
      sortie_force_ = out.ndt->force_n;
      const Status accepted = mission_.setConfig(buildConfig());
      if (!accepted) {
        OMNI_WARN("ndt_mission: sortie force %.2f N refused (%s)", out.ndt->force_n, accepted.error().c_str());
      }
    } else {
      r.action = ndt::Action::Abort;
    }
    commands.push_back(r);
  }
  for (const sortie::SortieLogLine &line : out.log) {
    if (line.warning) {
      OMNI_WARN("%s", line.text.c_str());
    } else {
      OMNI_INFO("%s", line.text.c_str());
    }
  }
  if (out.status_changed) sortie_status_changed_ = true;
  if (out.finished) finishSortie();
}

void NdtMissionModule::finishSortie() {
  sortie_force_ = NAN;
  mission_.setConfig(buildConfig());
  if (report_path_.empty()) {
    OMNI_WARN("ndt_mission: sortie ended (%s); no report (no records file)", sortie_.log().end_reason.c_str());
    return;
  }
  const std::string dir = std::filesystem::path(report_path_).parent_path().string();
  sortie_log_path_ = dir + "/sortie_log.json";
  const Status saved = sortie::saveSortieLog(sortie_.log(), sortie_log_path_);
  if (!saved) OMNI_ERR("ndt_mission: sortie log not written: %s", saved.error().c_str());
  const auto files = sortie::writeReportFiles(sortie_.plan(), report_path_, saved ? sortie_log_path_ : "", dir);
  if (!files) {
    OMNI_ERR("ndt_mission: sortie report not written: %s", files.error().c_str());
    return;
  }
  sortie_json_ = files.value().json;
  sortie_html_ = files.value().html;
  size_t measured = 0;
  for (const sortie::PointLog &p : sortie_.log().points) measured += p.status == "measured";
  OMNI_INFO("ndt_mission: sortie %s: %zu/%zu points measured in %.0f s; report %s", sortie_.log().end_reason.c_str(),
            measured, sortie_.log().points.size(), sortie_.log().total_s, sortie_html_.c_str());
}

int NdtMissionModule::sortieCommand(platform::Shell &shell, const platform::Args &args) {
  const char *usage = "sortie <plan.yaml> | abort | wait <timeout_s>   (plan names relative to ROMFS)";
  if (args.size() == 4 && args[2] == "wait") {
    // Lets time pass until the sortie has ended (lockstep: simulated time); 1 on the timeout.
    double seconds = 0;
    if (!platform::parse_double(args[3], seconds) || !(seconds > 0 && seconds <= 1e5)) return shell.usage("ndt_mission", usage);
    auto ended = [this] {
      std::lock_guard<std::mutex> lock(sortie_mutex_);
      return !pending_plan_ && !sortie_.active();
    };
    const bool done = shell.wait_until(ended, static_cast<hrt_abstime>(seconds * 1e6), 100_ms);
    if (!done) shell.out() << "ndt_mission: sortie still under way after " << args[3] << " s\n";
    return done ? 0 : 1;
  }
  if (args.size() != 3) return shell.usage("ndt_mission", usage);
  if (args[2] == "abort") {
    std::lock_guard<std::mutex> lock(sortie_mutex_);
    pending_abort_ = true;
    shell.out() << "ndt_mission: sortie abort sent\n";
    return 0;
  }
  auto plan = sortie::loadPlan(platform::romfs_path(args[2]));
  if (!plan) {
    OMNI_ERR("ndt_mission: sortie refused before take-off: %s", plan.error().c_str());
    shell.out() << "ndt_mission: sortie refused before take-off: " << plan.error() << '\n';
    return 1;
  }
  {
    std::lock_guard<std::mutex> lock(sortie_mutex_);
    pending_plan_ = std::move(plan.value());
  }
  shell.out() << "ndt_mission: sortie of " << args[2] << " sent (progress in the log and `ndt_mission status`)\n";
  return 0;
}

ndt::Input NdtMissionModule::gatherInputs(hrt_abstime now) {
  ndt::Input &in = in_;
  in.now_us = now;
  arm_status_s arm;
  if (arm_status_sub_.update(&arm)) {
    in.arm.received_us = now;
    in.arm.mode = static_cast<ndt::ArmMode>(std::min<uint8_t>(arm.mode, arm_setpoint_s::MODE_HOLD));
    in.arm.tip_position_m = vec3(arm.ee_position);
    in.arm.tip_orientation = quat(arm.ee_q);
    in.arm.contact_force_n = static_cast<double>(arm.contact_force);
    in.arm.contact = arm.contact;
    in.arm.contact_lost = arm.contact_lost;
    in.arm.aborted = arm.aborted;
    in.arm.hold = arm.hold;
    in.arm.hold_reason = static_cast<ndt::ArmHoldReason>(std::min<uint8_t>(arm.hold_reason, arm_status_s::HOLD_OTHER));
  }
  ft_sensor_wrench_s w;
  if (wrench_sub_.update(&w)) {
    in.ft.received_us = now;
    in.ft.stale = w.stale;
    in.ft.saturated = w.saturated;
    in.ft.not_finite = w.not_finite;
    in.ft.tared = w.tared;
    in.ft.tare_state = static_cast<ndt::TareState>(std::min<uint8_t>(w.tare_state, ft_sensor_wrench_s::TARE_REFUSED_NOISY));
    in.ft.tare_command_id = w.tare_command_id;
    in.ft.force = vec3(w.force);
  }
  thickness_sample_s t;
  in.gauge.fresh = thickness_sub_.update(&t);
  if (in.gauge.fresh) {
    in.gauge.timestamp_us = t.timestamp_sample;
    in.gauge.valid = t.valid;
    in.gauge.thickness = static_cast<double>(t.thickness);
    in.gauge.echo_count = t.echo_count;
    in.gauge.velocity = static_cast<double>(t.velocity);
  }
  couplant_pump_s p;
  if (pump_status_sub_.update(&p)) {
    in.pump.received_us = now;
    in.pump.command_id = p.command_id;
    in.pump.running = p.run;
    in.pump.ran_for_s = static_cast<double>(p.duration);
    in.pump.empty = p.empty;
  }
  vehicle_status_s vs;
  if (vehicle_status_sub_.update(&vs)) {
    in.vehicle.status_received_us = now;
    in.vehicle.armed = vs.arming_state == vehicle_status_s::ARMING_STATE_ARMED;
    in.vehicle.landed = vs.landed;
    in.vehicle.position_mode = vs.nav_state == vehicle_status_s::NAVIGATION_STATE_POSCTL ||
                              vs.nav_state == vehicle_status_s::NAVIGATION_STATE_AUTO_LOITER ||
                              vs.nav_state == vehicle_status_s::NAVIGATION_STATE_OFFBOARD;
    in.vehicle.rc_lost = vs.rc_signal_lost;
    in.vehicle.vision_lost = vs.vision_lost;
    nav_state_ = vs.nav_state;
  }
  vehicle_odometry_s odo;
  if (odometry_sub_.update(&odo)) {
    constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    in.vehicle.pose_received_us = now;
    in.vehicle.attitude = quat(odo.q);
    in.vehicle.position = odo.pose_frame == vehicle_odometry_s::POSE_FRAME_NED ? vec3(odo.position)
                                                                              : Eigen::Vector3d::Constant(kNaN);
    const Eigen::Vector3d v = vec3(odo.velocity);
    if (odo.velocity_frame == vehicle_odometry_s::VELOCITY_FRAME_NED) {
      in.vehicle.velocity = v;
    } else if (odo.velocity_frame == vehicle_odometry_s::VELOCITY_FRAME_BODY_FRD && in.vehicle.attitude.norm() > 0.5) {
      in.vehicle.velocity = in.vehicle.attitude.normalized() * v;
    } else {
      in.vehicle.velocity.setConstant(kNaN);
    }
  }
  battery_status_s b;
  if (battery_sub_.update(&b)) {
    in.vehicle.battery_received_us = now;
    const double remaining = static_cast<double>(b.remaining);
    in.vehicle.battery_remaining = std::isfinite(remaining) && remaining >= 0.0 ? remaining : std::nan("");
    in.vehicle.battery_warning = b.warning;
  }
  manual_control_setpoint_s m;
  if (manual_sub_.update(&m)) {
    in.rc.received_us = now;
    in.rc.valid = m.valid;
    in.rc.ndt_switch = static_cast<double>(m.aux1);
  }
  return in;
}

std::vector<ndt::CommandRequest> NdtMissionModule::gatherCommands(hrt_abstime now) {
  std::vector<ndt::CommandRequest> requests;
  pending_acks_.clear();
  vehicle_command_s cmd;
  for (int i = 0; i < kCommandsPerRun && command_sub_.update(&cmd); ++i) {
    if (cmd.command != vehicle_command_s::VEHICLE_CMD_DO_NDT) continue;
    if (std::isfinite(cmd.param1) && (std::lround(cmd.param1) == sortie_plan_status_s::NDT_ACTION_SORTIE_START ||
                                      std::lround(cmd.param1) == sortie_plan_status_s::NDT_ACTION_SORTIE_ABORT)) {
      sortie_commands_.push_back(cmd);  // the sortie's, handled with the plan upload
      continue;
    }
    const PendingAck ack{cmd.command, cmd.source_system, cmd.source_component, cmd.from_external};
    const double action = static_cast<double>(cmd.param1);
    const double point = static_cast<double>(cmd.param2);
    const bool action_ok = std::isfinite(action) && (std::lround(action) >= vehicle_command_s::NDT_ACTION_START &&
                                                      std::lround(action) <= vehicle_command_s::NDT_ACTION_ABORT);
    const bool point_ok = !std::isfinite(point) || point < 0.0 ||
                          (std::abs(point - std::round(point)) < 1e-3 && point <= 4294967295.0);
    if (!action_ok || !point_ok) {
      OMNI_WARN("ndt_mission: DO_NDT refused: %s (param1 %g, param2 %g)", action_ok ? "bad point id" : "unknown action",
                action, point);
      acknowledge(ack, vehicle_command_ack_s::VEHICLE_CMD_RESULT_DENIED, 0, now);
      continue;
    }
    ndt::CommandRequest r;
    const long a = std::lround(action);
    r.action = a == vehicle_command_s::NDT_ACTION_START  ? ndt::Action::Start
               : a == vehicle_command_s::NDT_ACTION_NEXT ? ndt::Action::Next
                                                         : ndt::Action::Abort;
    r.source = cmd.source_component == kShellComponent && !cmd.from_external ? ndt::Source::Shell : ndt::Source::Command;
    r.point_id = std::isfinite(point) && point >= 0.0 ? static_cast<int64_t>(std::llround(point)) : -1;
    r.tag = static_cast<uint32_t>(pending_acks_.size());
    pending_acks_.push_back(ack);
    requests.push_back(r);
  }
  return requests;
}

void NdtMissionModule::acknowledge(const PendingAck &ack, uint8_t result, int32_t reason, hrt_abstime now) {
  vehicle_command_ack_s a{};
  a.timestamp = now;
  a.command = ack.command;
  a.result = result;
  a.result_param2 = reason;
  a.target_system = ack.source_system;
  a.target_component = ack.source_component;
  a.from_external = ack.from_external;
  ack_pub_.publish(a);
}

void NdtMissionModule::publish(const ndt::Output &out, hrt_abstime now) {
  if (out.arm.publish) {
    arm_setpoint_s s{};
    s.timestamp = now;
    s.mode = static_cast<uint8_t>(out.arm.mode);
    put(out.arm.position, s.position);
    s.q[0] = static_cast<float>(out.arm.orientation.w());
    s.q[1] = static_cast<float>(out.arm.orientation.x());
    s.q[2] = static_cast<float>(out.arm.orientation.y());
    s.q[3] = static_cast<float>(out.arm.orientation.z());
    s.force = static_cast<float>(out.arm.force);
    arm_setpoint_pub_.publish(s);
  }
  if (out.pump.publish) {
    couplant_pump_s p{};
    p.timestamp = now;
    p.command_id = out.pump.command_id;
    p.run = out.pump.run;
    p.duration = static_cast<float>(out.pump.duration);
    p.gel_remaining = NAN;
    pump_pub_.publish(p);
  }
  if (out.tare.publish) {
    ft_sensor_command_s c{};
    c.timestamp = now;
    c.command_id = out.tare.command_id;
    c.command = ft_sensor_command_s::COMMAND_TARE;
    ft_command_pub_.publish(c);
  }
  for (const ndt::LogLine &line : out.log) {
    if (line.warning) {
      OMNI_WARN("%s", line.text.c_str());
    } else {
      OMNI_INFO("%s", line.text.c_str());
    }
  }
  for (const ndt::CommandResult &r : out.results) {
    if (r.source == ndt::Source::Rc || r.tag >= pending_acks_.size()) continue;
    const uint8_t result = r.accepted                        ? vehicle_command_ack_s::VEHICLE_CMD_RESULT_ACCEPTED
                           : r.reason != ndt::Reason::None || r.message.rfind("busy", 0) == 0
                               ? vehicle_command_ack_s::VEHICLE_CMD_RESULT_TEMPORARILY_REJECTED
                               : vehicle_command_ack_s::VEHICLE_CMD_RESULT_DENIED;
    acknowledge(pending_acks_[r.tag], result, static_cast<int32_t>(r.reason), now);
  }
  if (out.status_changed || sortie_status_changed_ || now - last_status_publish_ >= kStatusInterval || last_status_publish_ == 0) {
    sortie_status_changed_ = false;
    const ndt::Status &st = out.status;
    ndt_mission_status_s s{};
    s.timestamp = now;
    s.phase = static_cast<uint8_t>(st.phase);
    s.progress = static_cast<float>(st.progress);
    s.point_id = st.point_id;
    s.cycle = st.cycle;
    s.cycles_ok = st.cycles_ok;
    s.cycles_failed = st.cycles_failed;
    s.reseats = st.reseats;
    s.source = static_cast<uint8_t>(st.source);
    s.last_reason = static_cast<uint8_t>(st.last_reason);
    s.active = st.active;
    const bool sortie = sortie_.phase() != sortie::SortiePhase::Idle;
    s.point_index = sortie ? static_cast<uint16_t>(sortie_.pointIndex()) : 0;
    s.point_count = sortie ? static_cast<uint16_t>(sortie_.pointCount()) : 0;
    s.points_done = sortie ? static_cast<uint16_t>(sortie_.pointsDone()) : 0;
    s.sortie_phase = static_cast<uint8_t>(sortie_.phase());
    status_pub_.publish(s);
    last_status_publish_ = now;
  }
  if (out.record) writeRecord(*out.record, now);
}

void NdtMissionModule::writeRecord(const inspection::MeasurementRecord &record_in, hrt_abstime now) {
  inspection::MeasurementRecord record = record_in;
  record.utc = inspection::utcNow();
  thickness_measurement_s m{};
  m.timestamp = now;
  m.timestamp_start = record.window_start_us;
  m.timestamp_end = record.window_end_us;
  m.point_id = record.point_id;
  m.cycle = record.cycle;
  m.status = record.ok ? thickness_measurement_s::STATUS_OK : thickness_measurement_s::STATUS_FAILED;
  m.reason = record.reason_code;
  const float nan = NAN;
  m.thickness_mean = record.ok ? static_cast<float>(record.thickness_mean_mm) : nan;
  m.thickness_std = record.ok ? static_cast<float>(record.thickness_std_mm) : nan;
  m.thickness_min = record.ok ? static_cast<float>(record.thickness_min_mm) : nan;
  m.thickness_max = record.ok ? static_cast<float>(record.thickness_max_mm) : nan;
  m.sample_count = record.sample_count;
  m.no_reading_count = record.no_reading_count;
  m.echo_count = record.echo_count;
  m.velocity = static_cast<float>(record.velocity_m_s);
  m.force_setpoint = static_cast<float>(record.force_setpoint_n);
  m.force_mean = static_cast<float>(record.force_mean_n);
  m.force_std = static_cast<float>(record.force_std_n);
  m.alignment_error = static_cast<float>(record.alignment_error_deg);
  put(record.ee_position_ned_m, m.ee_position);
  put(record.ee_q_ned, m.ee_q);
  put(record.base_position_ned_m, m.base_position);
  put(record.base_q_ned, m.base_q);
  measurement_pub_.publish(m);
  ++records_;

  if (!param_report_en_.get() || report_path_.empty()) return;
  if (!writer_.isOpen()) {
    report_error_ = writer_.open(report_path_).error();  // the disk may be back
  }
  const std::string error = report_error_.empty() ? writer_.append(record).error() : report_error_;
  if (!error.empty()) {
    ++report_errors_;
    report_error_ = error;
    writer_.close();
    OMNI_ERR("ndt_mission: record p%u c%u not written: %s", record.point_id, record.cycle, error.c_str());
  }
}

int NdtMissionModule::custom_command(platform::Shell &shell, const platform::Args &args) {
  const std::string &verb = args[1];
  if (verb == "sortie") return sortieCommand(shell, args);
  float action = 0.f;
  if (verb == "start") {
    action = vehicle_command_s::NDT_ACTION_START;
  } else if (verb == "next") {
    action = vehicle_command_s::NDT_ACTION_NEXT;
  } else if (verb == "abort") {
    action = vehicle_command_s::NDT_ACTION_ABORT;
  } else {
    return -1;
  }
  float point = -1.f;
  if (args.size() > 3 || (args.size() == 3 && verb == "abort")) {
    return shell.usage("ndt_mission", verb == "abort" ? "abort" : verb + " [point_id]");
  }
  if (args.size() == 3) {
    long long id = 0;
    if (!platform::parse_int(args[2], id) || id < 0 || id > 16777216) {  // exact in param2 (float32)
      return shell.usage("ndt_mission", verb + " [point_id 0..16777216]");
    }
    point = static_cast<float>(id);
  }
  vehicle_command_s cmd{};
  cmd.timestamp = hrt_absolute_time();
  cmd.command = vehicle_command_s::VEHICLE_CMD_DO_NDT;
  cmd.param1 = action;
  cmd.param2 = point;
  cmd.param7 = NAN;
  cmd.source_component = kShellComponent;
  command_pub_.publish(cmd);
  shell.out() << "ndt_mission: " << verb << " sent (result in the log and `ndt_mission status`)\n";
  return 0;
}

void NdtMissionModule::print_status(std::ostream &out) const {
  const ndt::Status &s = mission_.status();
  char line[300];
  std::snprintf(line, sizeof(line),
                "%s %.0f %%, point %u cycle %u, reseats %u, source %s; cycles ok %u failed %u, last reason %s\n",
                ndt::toString(s.phase), 100.0 * s.progress, s.point_id, s.cycle, s.reseats, ndt::toString(s.source),
                s.cycles_ok, s.cycles_failed, ndt::toString(s.last_reason));
  out << line;
  std::snprintf(line, sizeof(line), "  report %s: %s, %llu records written this boot, %llu write errors%s%s\n",
                report_path_.empty() ? "(none)" : report_path_.c_str(),
                writer_.isOpen() ? "open" : (param_report_en_.get() ? "NOT OPEN" : "disabled (NDT_REPORT_EN)"),
                static_cast<unsigned long long>(writer_.recordsWritten()), static_cast<unsigned long long>(report_errors_),
                report_error_.empty() ? "" : ", last: ", report_error_.c_str());
  out << line;
  if (!config_error_.empty()) out << "  last parameter error: " << config_error_ << '\n';
  sortie_plan_status_s p;
  {
    std::lock_guard<std::mutex> lock(plan_status_mutex_);  // the copy of the last publication
    p = plan_status_shown_;
  }
  if (p.upload_id != 0) {
    static constexpr const char *kStates[] = {"none", "receiving", "accepted", "refused", "started"};
    std::snprintf(line, sizeof(line), "  plan upload %u: %s, %u/%u chunks, %u points%s%s\n", p.upload_id,
                  p.state < 5 ? kStates[p.state] : "?", p.chunks_received, p.chunk_count, p.point_count,
                  p.error[0] != '\0' ? ": " : "", p.error);
    out << line;
  }
  if (sortie_.phase() != sortie::SortiePhase::Idle) {
    std::snprintf(line, sizeof(line), "  sortie %s: %s, point %zu/%zu (%s), %zu done, try %d%s%s\n",
                  sortie_.plan().source.c_str(), sortie::toString(sortie_.phase()),
                  std::min(sortie_.pointsDone() + 1, sortie_.pointCount()),
                  sortie_.pointCount(), sortie_.plan().points[sortie_.pointIndex()].id.c_str(), sortie_.pointsDone(),
                  sortie_.tries(), sortie_.log().end_reason.empty() ? "" : ", ended: ",
                  sortie_.log().end_reason.c_str());
    out << line;
    if (!sortie_html_.empty()) out << "  sortie report " << sortie_html_ << '\n';
  }
}

}  // namespace omnindt

void register_module_ndt_mission(platform::ModuleRegistry &registry, platform::Shell &shell) {
  registry.add(shell, platform::make_module_info<omnindt::NdtMissionModule>(
                          "ndt_mission", "NDT inspection cycle: arm setpoints, pump, tare, records",
                          "  start [-r <report.jsonl>] [-u <urdf>]   (not running) start the module\n"
                          "  start [point_id]   a measurement cycle on a new point (or on point_id)\n"
                          "  next [point_id]    another cycle on the same point (or on point_id)\n"
                          "  abort              abort the cycle: safe retract to HOME\n"
                          "  sortie <plan.yaml>  fly an inspection plan (ROMFS-relative): take off, every point, land\n"
                          "  sortie abort       end the sortie: home and land\n"
                          "  sortie wait <s>    let time pass until the sortie ended (1 after <s>)\n"));
}
