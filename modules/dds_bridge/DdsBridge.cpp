#include "DdsBridge.hpp"

#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "platform/romfs.hpp"
#include "uorb/topics/parameter_update.hpp"
#include "uorb/topics/uorb_topics.hpp"
#include "ulog/log.hpp"


namespace omnindt {

using namespace time_literals;
using dds::Reject;

// The reasons of lib/dds and the status message are one list.
static_assert(static_cast<int>(Reject::Malformed) == dds_bridge_status_s::REJECT_MALFORMED);
static_assert(static_cast<int>(Reject::NotFinite) == dds_bridge_status_s::REJECT_NOT_FINITE);
static_assert(static_cast<int>(Reject::Range) == dds_bridge_status_s::REJECT_RANGE);
static_assert(static_cast<int>(Reject::Frame) == dds_bridge_status_s::REJECT_FRAME);
static_assert(static_cast<int>(Reject::Stale) == dds_bridge_status_s::REJECT_STALE);
static_assert(static_cast<int>(Reject::Future) == dds_bridge_status_s::REJECT_FUTURE);
static_assert(static_cast<int>(Reject::NoTimesync) == dds_bridge_status_s::REJECT_NO_TIMESYNC);
static_assert(static_cast<int>(Reject::Unstamped) == dds_bridge_status_s::REJECT_UNSTAMPED);
static_assert(static_cast<int>(Reject::Rate) == dds_bridge_status_s::REJECT_RATE);
static_assert(static_cast<int>(Reject::Unsupported) == dds_bridge_status_s::REJECT_UNSUPPORTED);
static_assert(static_cast<int>(Reject::WrongTarget) == dds_bridge_status_s::REJECT_WRONG_TARGET);
static_assert(static_cast<int>(Reject::NoControlMode) == dds_bridge_status_s::REJECT_NO_CONTROL_MODE);
static_assert(static_cast<int>(Reject::QueueFull) == dds_bridge_status_s::REJECT_QUEUE_FULL);
static_assert(static_cast<int>(Reject::TypeMismatch) == dds_bridge_status_s::REJECT_TYPE_MISMATCH);
static_assert(static_cast<int>(Reject::Count) == dds_bridge_status_s::REJECT_REASON_COUNT);
static_assert(static_cast<size_t>(Reject::Count) <= sizeof(dds_bridge_status_s::rejects) / sizeof(uint32_t));

namespace {
constexpr hrt_abstime kStatusInterval = 1_s;

uORB::DeviceNode *advertise(const orb_metadata *meta) {
  uORB::DeviceNode *n = uORB::Manager::instance().get_or_create(meta, 0);
  if (n != nullptr) n->add_publisher();
  return n;
}
}  // namespace

DdsBridge::DdsBridge()
    : WorkItem("dds_bridge", kDdsBridgeQueue), parameter_update_sub_(ORB_ID(parameter_update), 1_s) {}

DdsBridge::~DdsBridge() {
  // Nothing may schedule us once Deinit() starts (a ScheduleNow racing it could queue a Run()
  // on a destroyed module): uORB callbacks off (unregistering waits for one in flight), inbound
  // queues closed (their callbacks schedule under the queue's lock).
  for (auto &out : outbound_) out->sub->unregisterCallback();
  for (auto &in : inbound_) {
    std::lock_guard lock(in->mutex);
    in->closed = true;
  }
  ScheduleClear();
  Deinit();
  // Readers first: their callbacks use the queues of their Inbound.
  for (auto &in : inbound_) in->reader.reset();
  for (auto &out : outbound_) out->writer.reset();
  participant_.reset();
  for (uORB::DeviceNode *n : {status_node_, timesync_status_node_}) {
    if (n != nullptr) n->remove_publisher();
  }
  for (auto &in : inbound_) {
    if (in->node != nullptr) in->node->remove_publisher();
  }
}

std::unique_ptr<DdsBridge> DdsBridge::create(platform::Shell &, const platform::Args &args, std::string &error) {
  DdsBridgeOptions o;
  for (size_t i = 2; i < args.size(); ++i) {
    const std::string &a = args[i];
    auto value = [&](std::string &out) {
      if (i + 1 >= args.size()) return false;
      out = args[++i];
      return true;
    };
    std::string v;
    if (a == "-d") {
      long long d = 0;
      if (!value(v) || !platform::parse_int(v, d) || d < 0 || d > 232) {
        error = "-d needs a domain id 0..232";
        return nullptr;
      }
      o.domain_id = static_cast<int>(d);
    } else if (a == "-n") {
      if (!value(o.ns)) {
        error = "-n needs a namespace (\"\" for none)";
        return nullptr;
      }
      o.ns_set = true;
    } else if (a == "-t") {
      if (!value(o.topics_file)) {
        error = "-t needs a topic table file";
        return nullptr;
      }
    } else if (a == "-x") {
      if (!value(o.xml_file)) {
        error = "-x needs a Fast DDS XML profile file";
        return nullptr;
      }
    } else if (a == "-P") {
      if (!value(o.xml_profile)) {
        error = "-P needs a participant profile name";
        return nullptr;
      }
    } else {
      error = "unknown option '" + a + "'";
      return nullptr;
    }
  }
  auto module = std::make_unique<DdsBridge>();
  if (const omnindt::Status initialised = module->init(o); !initialised) {
    error = initialised.error();
    return nullptr;
  }
  return module;
}

void DdsBridge::updateParams() {
  ModuleParams::updateParams();
  dds::InboundLimits l;
  l.max_position_m = param_pos_max_.get();
  l.max_velocity_m_s = param_vel_max_.get();
  l.max_acceleration_m_s2 = param_acc_max_.get();
  l.stale_us = static_cast<uint64_t>(static_cast<double>(param_stale_.get()) * 1e6);
  l.future_us = static_cast<uint64_t>(static_cast<double>(param_future_.get()) * 1e6);
  l.system_id = static_cast<uint8_t>(param_sys_id_.get());
  checker_.set_limits(l);
}

omnindt::Status DdsBridge::init(const DdsBridgeOptions &o) {
  using omnindt::Status;
  updateParams();
  // Where and who: namespace, domain, participant.
  std::string ns = o.ns_set ? o.ns : (param_ns_idx_.get() >= 0 ? "uav_" + std::to_string(param_ns_idx_.get()) : "");
  auto normalized = dds::normalize_namespace(ns);
  if (!normalized.ok()) {
    return Status::failure(normalized.error());
  }
  ns_ = normalized.value();
  domain_id_ = o.domain_id >= 0 ? o.domain_id : param_domain_.get();
  const std::string topics = o.topics_file.empty() ? platform::romfs_path("dds/dds_topics.yaml") : o.topics_file;
  auto table = dds::load_topic_table(topics);
  if (!table.ok()) {
    return Status::failure(table.error());
  }
  dds::ParticipantConfig cfg;
  cfg.domain_id = domain_id_;
  cfg.name = ns_.empty() ? "omnindt" : "omnindt/" + ns_;
  if (!o.xml_file.empty() || param_net_prof_.get()) {
    cfg.xml_file = o.xml_file.empty() ? platform::romfs_path("dds/network_profile.xml") : o.xml_file;
    cfg.xml_profile = o.xml_profile;
    profile_ = cfg.xml_file + " (profile " + cfg.xml_profile + ")";
  } else {
    profile_ = "loopback only (127.0.0.1 + shared memory)";
  }
  auto participant = dds::DdsParticipant::create(cfg);
  if (!participant.ok()) {
    return Status::failure(participant.error());
  }
  participant_ = std::move(participant.value());

  for (dds::TopicEntry &e : table.value().publications) {
    // Parameters named in `fill` (e.g. system_id: param DDS_SYS_ID) take their value now.
    if (!e.fill_params.empty()) {
      for (const auto &[field, param] : e.fill_params) {
        const int idx = ParamStore::instance().find(param);
        if (idx < 0) {
          return Status::failure(topics + ": " + e.topic + ": fill " + field + ": no parameter " + param);
        }
        for (auto &[name, value] : e.mapping.fill) {
          if (name == field) value = ParamStore::instance().get(idx);
        }
      }
      auto codec = dds::CdrCodec::create(e.codec->uorb(), e.wire, e.mapping);
      if (!codec.ok()) {
        return Status::failure(codec.error());
      }
      e.codec = std::make_shared<const dds::CdrCodec>(std::move(codec.value()));
    }
    auto out = std::make_unique<Outbound>();
    out->entry = e;
    const std::string wire = dds::wire_topic(ns_, true, e.wire_name);
    auto writer = participant_->create_writer(wire, *out->entry.codec, e.qos);
    if (!writer.ok()) {
      return Status::failure(writer.error());
    }
    out->writer = std::move(writer.value());
    // 5 % slack: a topic published at exactly the limit is not thinned by jitter.
    out->interval = e.rate_limit_hz > 0 ? static_cast<hrt_abstime>(1e6 / e.rate_limit_hz) : 0;
    out->limiter = dds::RateLimiter(e.rate_limit_hz, 2.0);
    // Woken at most twice per rate-limit interval: a topic at the limit wakes us every time, a
    // faster one (sensor_combined at 1 kHz behind a 100 Hz limit) not at every publication.
    out->sub = std::make_unique<WakeOnPublish>(this, e.meta, out->interval / 2, e.instance);
    out->buffer.resize(e.meta->o_size / 8 + 1);
    if (std::strcmp(e.meta->o_name, "timesync_reply") == 0) timesync_reply_ = out.get();
    outbound_.push_back(std::move(out));
  }
  for (dds::TopicEntry &e : table.value().subscriptions) {
    auto in = std::make_unique<Inbound>();
    in->entry = e;
    in->limiter = dds::RateLimiter(e.rate_limit_hz, dds::RateLimiter::default_burst(e.rate_limit_hz));
    if (e.check != dds::InboundCheck::TimesyncRequest) in->node = advertise(e.meta);
    Inbound *raw = in.get();
    const size_t size = e.meta->o_size;
    const std::string wire = dds::wire_topic(ns_, false, e.wire_name);
    auto reader = participant_->create_reader(wire, *in->entry.codec, e.qos, [this, raw, size](const void *s, const dds::SampleMeta &meta) {
      InboundSample sample{hrt_absolute_time(), meta, std::vector<uint64_t>(size / 8 + 1)};
      std::memcpy(sample.data.data(), s, size);
      std::lock_guard lock(raw->mutex);
      if (raw->closed) return;  // the bridge is stopping
      if (raw->queue.size() >= kInboundQueue) {
        raw->overflow.fetch_add(1, std::memory_order_relaxed);  // counted as QUEUE_FULL in Run()
        return;
      }
      raw->queue.push_back(std::move(sample));
      ScheduleNow();  // published at the bridge's next turn, not the next tick (under the lock: see ~DdsBridge)
    });
    if (!reader.ok()) {
      return Status::failure(reader.error());
    }
    in->reader = std::move(reader.value());
    inbound_.push_back(std::move(in));
  }
  status_node_ = advertise(ORB_ID(dds_bridge_status));
  timesync_status_node_ = advertise(ORB_ID(timesync_status));
  // Only now may Run() look at the tables (a reader's callback may already have scheduled it).
  ready_.store(true, std::memory_order_release);
  for (auto &out : outbound_) out->sub->registerCallback();
  OMNI_INFO("dds_bridge: domain %d, %s%s, %zu out, %zu in, %s", domain_id_, ns_.empty() ? "no namespace" : "namespace ",
            ns_.c_str(), outbound_.size(), inbound_.size(), profile_.c_str());
  // Publications and arrivals wake the bridge; the tick sends what a rate limit held back and
  // publishes the status.
  ScheduleOnInterval(static_cast<hrt_abstime>(1e6 / param_rate_.get()));
  return Status::success();
}

dds::InboundClock DdsBridge::clock_at(hrt_abstime arrival) const {
  return dds::InboundClock{arrival, timesync_.converged(arrival), timesync_.offset_us()};
}

void DdsBridge::Run() {
  if (!ready_.load(std::memory_order_acquire)) return;
  if (parameter_update_sub_.updated()) {
    parameter_update_s u;
    parameter_update_sub_.update(&u);
    updateParams();
  }
  const hrt_abstime now = hrt_absolute_time();
  for (auto &in : inbound_) drain(*in, now);
  for (auto &out : outbound_) send(*out, now);
  if (!status_sent_ || now - last_status_ >= kStatusInterval) {
    // (dds_bridge_status is one of the topics we send: its publication wakes us once more.)
    publish_status(now);
    last_status_ = now;
    status_sent_ = true;
    for (const std::string &report : participant_->take_mismatch_reports()) {
      OMNI_WARN("dds_bridge: %s", report.c_str());
    }
  }
}

void DdsBridge::reject(Inbound &in, Reject r) {
  in.rejected.fetch_add(1, std::memory_order_relaxed);
  in.rejects[static_cast<size_t>(r)].fetch_add(1, std::memory_order_relaxed);
  rejects_[static_cast<size_t>(r)].fetch_add(1, std::memory_order_relaxed);
  rejected_total_.fetch_add(1, std::memory_order_relaxed);
}

void DdsBridge::drain(Inbound &in, hrt_abstime now) {
  std::deque<InboundSample> samples;
  {
    std::lock_guard lock(in.mutex);
    samples.swap(in.queue);
  }
  for (uint32_t n = in.overflow.exchange(0); n > 0; --n) reject(in, Reject::QueueFull);
  for (InboundSample &s : samples) {
    if (s.meta.type_mismatch) {
      reject(in, Reject::TypeMismatch);
      continue;
    }
    if (s.meta.error != dds::DecodeError::None) {
      reject(in, Reject::Malformed);
      continue;
    }
    if (!in.limiter.allow(s.arrival)) {
      reject(in, Reject::Rate);
      continue;
    }
    if (auto r = checker_.check(in.entry.check, s.data.data(), clock_at(s.arrival))) {
      reject(in, *r);
      continue;
    }
    in.accepted.fetch_add(1, std::memory_order_relaxed);
    accepted_.fetch_add(1, std::memory_order_relaxed);
    if (in.entry.check == dds::InboundCheck::TimesyncRequest) {
      timesync_s request;
      std::memcpy(&request, s.data.data(), sizeof request);
      answer_timesync(request, s.arrival, now);
    } else if (in.node != nullptr) {
      in.node->publish(s.data.data());
    }
  }
}

void DdsBridge::answer_timesync(const timesync_s &request, hrt_abstime arrival, hrt_abstime now) {
  if (request.client_id != timesync_client_) {
    timesync_.reset();
    timesync_client_ = request.client_id;
    have_reply_ = false;
  }
  // The companion's receive time of our previous reply completes that exchange.
  if (have_reply_ && request.previous_seq == last_reply_.seq && request.previous_client_receive != 0) {
    const dds::TimeSyncExchange x{last_reply_.client_send, last_reply_.server_receive, last_reply_.server_send,
                                  request.previous_client_receive};
    if (timesync_.update(x, now) != dds::TimeSyncEstimator::Result::RejectedRtt) {
      timesync_status_.timestamp = now;
      timesync_status_.source_protocol = timesync_status_s::SOURCE_PROTOCOL_DDS;
      timesync_status_.remote_timestamp = last_reply_.client_send;
      timesync_status_.observed_offset = timesync_.observed_us();
      timesync_status_.estimated_offset = timesync_.offset_us();
      timesync_status_.round_trip_time = timesync_.rtt_us();
      if (timesync_status_node_ != nullptr) timesync_status_node_->publish(&timesync_status_);
    }
  }
  timesync_s reply = request;
  reply.server_receive = arrival;
  reply.server_send = hrt_absolute_time();
  reply.timestamp = reply.server_send;
  reply.previous_seq = 0;
  reply.previous_client_receive = 0;
  last_reply_ = reply;
  have_reply_ = true;
  if (timesync_reply_ != nullptr) timesync_reply_->writer->write(&reply);
}

void DdsBridge::send(Outbound &out, hrt_abstime now) {
  if (out.sub == nullptr || out.writer == nullptr) return;
  if (&out == timesync_reply_) return;  // written by answer_timesync
  if (out.interval == 0) {
    // Every sample, queued ones one by one (thickness_measurement, vehicle_command, ...).
    // The buffer is raw storage sized by the topic table: untyped accessors (the bus checks typed ones).
    for (int i = 0; i < 64 && out.sub->update(static_cast<void *>(out.buffer.data())); ++i) {
      out.writer->write(out.buffer.data());
    }
    return;
  }
  // Rate-limited: a token bucket at the limit with a burst of 2, fed by the samples' own
  // timestamps, so a topic published at the limit goes out sample for sample whatever the jitter
  // of its publisher or of the bridge. A sample without a token waits (the tick retries it in
  // bridge time) unless a newer one replaces it.
  bool fresh = false;
  if (out.sub->update(static_cast<void *>(out.buffer.data()))) {
    out.pending = true;
    fresh = true;
  }
  if (!out.pending) return;
  uint64_t stamp;
  std::memcpy(&stamp, out.buffer.data(), sizeof stamp);  // every message starts with its timestamp
  if (!out.limiter.allow(fresh && stamp != 0 ? stamp : now)) return;
  out.writer->write(out.buffer.data());
  out.pending = false;
}

void DdsBridge::publish_status(hrt_abstime now) {
  dds_bridge_status_s s{};
  s.timestamp = now;
  s.domain_id = static_cast<uint8_t>(domain_id_);
  s.state = dds_bridge_status_s::STATE_RUNNING;
  s.publications = static_cast<uint16_t>(outbound_.size());
  s.subscriptions = static_cast<uint16_t>(inbound_.size());
  uint32_t readers = 0, writers = 0, errors = 0, max_write = 0;
  uint64_t sent = 0;
  for (const auto &out : outbound_) {
    readers += static_cast<uint32_t>(out->writer->matched_readers());
    sent += out->writer->stats().samples.load();
    errors += out->writer->stats().errors.load();
    max_write = std::max(max_write, out->writer->stats().max_write_us.load());
  }
  for (const auto &in : inbound_) writers += static_cast<uint32_t>(in->reader->matched_writers());
  s.matched_readers = static_cast<uint16_t>(readers);
  s.matched_writers = static_cast<uint16_t>(writers);
  s.type_mismatches = static_cast<uint16_t>(participant_->type_mismatches());
  s.samples_sent = sent;
  s.write_errors = errors;
  s.compute_time_us = max_write;
  s.samples_accepted = accepted_.load();
  s.samples_rejected = rejected_total_.load();
  for (size_t i = 0; i < rejects_.size(); ++i) s.rejects[i] = static_cast<uint32_t>(rejects_[i].load());
  s.timesync_converged = timesync_.converged(now);
  s.timesync_offset_us = timesync_.offset_us();
  s.timesync_rtt_us = timesync_.rtt_us();
  if (status_node_ != nullptr) status_node_->publish(&s);
  std::lock_guard lock(snapshot_mutex_);
  snapshot_ = s;
  snapshot_samples_ = timesync_.samples();
}

void DdsBridge::print_status(std::ostream &os) const {
  char line[256];
  std::snprintf(line, sizeof line, "domain %d, %s%s, %s\n", domain_id_, ns_.empty() ? "no namespace" : "namespace ",
                ns_.c_str(), profile_.c_str());
  os << line;
  {
    // The time sync as of the last status (1 Hz): Run() owns the estimator.
    std::lock_guard lock(snapshot_mutex_);
    std::snprintf(line, sizeof line, "time sync: %s, offset %" PRId64 " us, rtt %u us, %d exchanges\n",
                  snapshot_.timesync_converged ? "converged" : "none", snapshot_.timesync_offset_us,
                  snapshot_.timesync_rtt_us, snapshot_samples_);
  }
  os << line;
  os << "out (vehicle -> companion):\n";
  for (const auto &out : outbound_) {
    const auto &st = out->writer->stats();
    std::snprintf(line, sizeof line, "  %-44s %-40s %-9s %5.0f Hz  sent %8" PRIu64 "  readers %d  write max %u us\n",
                  out->writer->topic().c_str(), out->entry.wire->ros_type, dds::to_string(out->entry.qos_class),
                  out->entry.rate_limit_hz, st.samples.load(), out->writer->matched_readers(), st.max_write_us.load());
    os << line;
  }
  os << "in (companion -> vehicle):\n";
  for (const auto &in : inbound_) {
    std::snprintf(line, sizeof line, "  %-44s %-40s accepted %6" PRIu64 "  rejected %6" PRIu64 "  writers %d\n",
                  in->reader->topic().c_str(), in->entry.wire->ros_type, in->accepted.load(), in->rejected.load(),
                  in->reader->matched_writers());
    os << line;
    for (size_t r = 0; r < in->rejects.size(); ++r) {
      if (in->rejects[r].load() == 0) continue;
      std::snprintf(line, sizeof line, "      %-16s %u\n", dds::to_string(static_cast<Reject>(r)), in->rejects[r].load());
      os << line;
    }
  }
  std::snprintf(line, sizeof line, "rejected in total %" PRIu64 ", type mismatches %u\n", rejected_total_.load(),
                participant_->type_mismatches());
  os << line;
}

const dds::CdrCodec *DdsBridge::outbound_codec(const std::string &wire_name) const {
  for (const auto &out : outbound_) {
    if (out->entry.wire_name == wire_name) return out->entry.codec.get();
  }
  return nullptr;
}

int DdsBridge::custom_command(platform::Shell &shell, const platform::Args &args) {
  if (args[1] != "mapping") return -1;
  // Per topic: wire fields we fill and fields of ours that stay on the vehicle.
  auto list = [&](const dds::CdrCodec &c, const std::string &topic) {
    shell.out() << topic << " (" << c.uorb().ros_type << " -> " << c.wire().ros_type << ")\n";
    std::string filled, unsent;
    for (const auto &f : c.filled_fields()) filled += " " + f;
    for (const auto &f : c.unsent_fields()) unsent += " " + f;
    shell.out() << "  filled:" << (filled.empty() ? " -" : filled) << "\n  not sent:" << (unsent.empty() ? " -" : unsent)
                << "\n";
  };
  for (const auto &out : outbound_) list(*out->entry.codec, out->writer->topic());
  for (const auto &in : inbound_) list(*in->entry.codec, in->reader->topic());
  return 0;
}

}  // namespace omnindt

void register_module_dds_bridge(platform::ModuleRegistry &registry, platform::Shell &shell) {
  registry.add(shell, platform::make_module_info<omnindt::DdsBridge>(
                          "dds_bridge", "DDS bridge to companion computers (ROS 2-compatible, loopback by default)",
                          "  start [-d domain] [-n namespace] [-t topics.yaml] [-x profile.xml [-P profile]]\n"
                          "        defaults: DDS_DOM_ID, DDS_NS_IDX, ROMFS/dds/dds_topics.yaml, loopback only\n"
                          "        (DDS_NET_PROF 1: ROMFS/dds/network_profile.xml)\n"
                          "  mapping                     per topic: wire fields filled, our fields not sent\n"));
}
