#include "dds/VehicleLink.hpp"

#include <chrono>
#include <cstring>

#include "dds/TopicTable.hpp"

namespace omnindt::dds {

uint64_t companion_clock_us() {
  return static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch()).count());
}

VehicleLink::VehicleLink(DdsParticipant &participant, std::string ns)
    : participant_(participant), ns_(std::move(ns)), client_id_(std::random_device{}()) {}

std::string VehicleLink::out_topic(const std::string &name) const { return wire_topic(ns_, true, name); }
std::string VehicleLink::in_topic(const std::string &name) const { return wire_topic(ns_, false, name); }

Expected<bool> VehicleLink::subscribe(const std::string &name, const char *uorb_message, const char *wire_type,
                                      const QosSpec &qos, std::function<void(const void *)> callback,
                                      const MappingOptions &mapping) {
  const MessageDesc *uorb = find_uorb_message(uorb_message);
  const MessageDesc *wire = wire_type ? find_message(wire_type) : uorb;
  if (uorb == nullptr || wire == nullptr) return Expected<bool>::failure(std::string("unknown type for ") + name);
  auto codec = CdrCodec::create(*uorb, wire, mapping);
  if (!codec.ok()) return Expected<bool>::failure(codec.error());
  codecs_.push_back(std::make_unique<CdrCodec>(std::move(codec.value())));
  auto reader = participant_.create_reader(out_topic(name), *codecs_.back(), qos,
                                           [cb = std::move(callback)](const void *s, const SampleMeta &meta) {
                                             if (meta.error == DecodeError::None) cb(s);
                                           });
  if (!reader.ok()) return Expected<bool>::failure(reader.error());
  readers_.push_back(std::move(reader.value()));
  return true;
}

int VehicleLink::matched_subscriptions() const {
  int n = 0;
  for (const auto &r : readers_) n += r->matched_writers() > 0 ? 1 : 0;
  return n;
}

Expected<DdsWriter *> VehicleLink::publisher(const std::string &name, const char *uorb_message, const char *wire_type,
                                             const QosSpec &qos) {
  const MessageDesc *uorb = find_uorb_message(uorb_message);
  const MessageDesc *wire = wire_type ? find_message(wire_type) : uorb;
  if (uorb == nullptr || wire == nullptr) return Expected<DdsWriter *>::failure(std::string("unknown type for ") + name);
  auto codec = CdrCodec::create(*uorb, wire);
  if (!codec.ok()) return Expected<DdsWriter *>::failure(codec.error());
  codecs_.push_back(std::make_unique<CdrCodec>(std::move(codec.value())));
  auto writer = participant_.create_writer(in_topic(name), *codecs_.back(), qos);
  if (!writer.ok()) return Expected<DdsWriter *>::failure(writer.error());
  writers_.push_back(std::move(writer.value()));
  return writers_.back().get();
}

Expected<bool> VehicleLink::start_timesync() {
  auto w = publisher("timesync_request", "timesync", nullptr);
  if (!w.ok()) return Expected<bool>::failure(w.error());
  timesync_writer_ = w.value();
  return subscribe("timesync_reply", "timesync", nullptr, QosSpec{true, false, 4},
                   [this](const void *s) { on_reply(*static_cast<const timesync_s *>(s)); });
}

void VehicleLink::send_timesync_request() {
  if (timesync_writer_ == nullptr) return;
  timesync_s r{};
  {
    std::lock_guard lock(mutex_);
    r.client_id = client_id_;
    r.seq = ++seq_;
    r.previous_seq = last_reply_seq_;
    r.previous_client_receive = last_reply_receive_;
  }
  r.client_send = companion_clock_us();
  r.timestamp = r.client_send;
  timesync_writer_->write(&r);
}

void VehicleLink::on_reply(const timesync_s &reply) {
  const uint64_t t3 = companion_clock_us();
  std::lock_guard lock(mutex_);
  if (reply.client_id != client_id_) return;  // another companion's exchange
  estimator_.update({reply.client_send, reply.server_receive, reply.server_send, t3}, t3);
  last_reply_seq_ = reply.seq;
  last_reply_receive_ = t3;
}

bool VehicleLink::synced() const {
  std::lock_guard lock(mutex_);
  // The vehicle completes each exchange one request later than we do (it learns t3 from the
  // next request): two exchanges more than convergence needs, and its estimate has converged too.
  return estimator_.converged(companion_clock_us()) && estimator_.samples() >= TimeSyncConfig{}.converge_samples + 2;
}

int64_t VehicleLink::offset_us() const {
  std::lock_guard lock(mutex_);
  return estimator_.offset_us();
}

int64_t VehicleLink::to_companion(uint64_t vehicle_us) const {
  std::lock_guard lock(mutex_);
  return estimator_.to_companion(vehicle_us);
}

bool VehicleLink::send_command(vehicle_command_s cmd) {
  if (command_writer_ == nullptr) {
    auto w = publisher("vehicle_command", "vehicle_command", "px4_msgs/msg/VehicleCommand");
    if (!w.ok()) return false;
    command_writer_ = w.value();
  }
  cmd.timestamp = synced() ? companion_clock_us() : 0;
  cmd.from_external = true;
  return command_writer_->write(&cmd);
}

}  // namespace omnindt::dds
