// Fast DDS 2.9 behind DdsParticipant.hpp. Read that header for the guarantees; this file only
// spells them in Fast DDS terms.
#include "dds/DdsParticipant.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include <chrono>
#include <map>
#include <set>
#include <sstream>

namespace omnindt::dds {

namespace fdds = eprosima::fastdds::dds;  // not `dds`: Fast DDS declares a global namespace dds
namespace rtps = eprosima::fastrtps::rtps;

std::string user_data_for_hash(const char *type_hash) { return std::string("typehash=") + type_hash + ";"; }

std::string type_hash_from_user_data(const std::string &user_data) {
  const std::string key = "typehash=";
  const size_t at = user_data.find(key);
  if (at == std::string::npos) return "";
  const size_t end = user_data.find(';', at);
  return user_data.substr(at + key.size(), end == std::string::npos ? std::string::npos : end - at - key.size());
}

namespace {

// What write() and take() hand to the type: the codec of the endpoint and the uORB struct.
struct CodecSample {
  const CdrCodec *codec;
  void *uorb;
  DecodeError error;
};

// One TopicDataType per wire type and participant; the field mapping travels with each sample,
// so two endpoints may map different uORB messages onto the same wire type.
class MappedTopicType final : public fdds::TopicDataType {
 public:
  explicit MappedTopicType(const MessageDesc &wire) {
    setName(wire.dds_type);
    const uint32_t body = cdr_body_size(wire);
    m_typeSize = (body + 3) / 4 * 4 + kEncapsulationSize;  // as fastddsgen: submessage alignment + header
    m_isGetKeyDefined = false;
  }
  bool serialize(void *data, rtps::SerializedPayload_t *payload) override {
    const auto *s = static_cast<const CodecSample *>(data);
    const uint32_t n = s->codec->serialize(s->uorb, payload->data, payload->max_size);
    if (n == 0) return false;
    payload->length = n;
    payload->encapsulation = CDR_LE;
    return true;
  }
  bool deserialize(rtps::SerializedPayload_t *payload, void *data) override {
    auto *s = static_cast<CodecSample *>(data);
    if (s->codec == nullptr) return false;
    s->error = s->codec->deserialize(payload->data, payload->length, s->uorb);
    return true;  // a malformed sample is reported through s->error, and counted by the caller
  }
  std::function<uint32_t()> getSerializedSizeProvider(void *data) override {
    const auto *s = static_cast<const CodecSample *>(data);
    const uint32_t size = s != nullptr && s->codec != nullptr ? s->codec->serialized_size() : m_typeSize;
    return [size] { return size; };
  }
  void *createData() override { return new CodecSample{nullptr, nullptr, DecodeError::None}; }
  void deleteData(void *data) override { delete static_cast<CodecSample *>(data); }
  bool getKey(void *, rtps::InstanceHandle_t *, bool) override { return false; }
  inline bool is_bounded() const override { return true; }
  inline bool is_plain() const override { return false; }  // our memory layout is not CDR
};

std::string locator_string(const rtps::Locator_t &l) {
  std::ostringstream s;
  switch (l.kind) {
    case LOCATOR_KIND_UDPv4: s << "UDPv4:" << rtps::IPLocator::toIPv4string(l); break;
    case LOCATOR_KIND_SHM: s << "SHM:"; break;
    default: s << "kind" << l.kind << ":" << rtps::IPLocator::ip_to_string(l); break;
  }
  s << ":" << l.port;
  return s.str();
}

template <class List>
std::vector<std::string> locator_strings(const List &list) {
  std::vector<std::string> out;
  for (const rtps::Locator_t &l : list) out.push_back(locator_string(l));
  return out;
}

std::string octets_to_string(const std::vector<rtps::octet> &v) { return std::string(v.begin(), v.end()); }

rtps::Locator_t loopback_locator() {
  rtps::Locator_t l;
  l.kind = LOCATOR_KIND_UDPv4;
  rtps::IPLocator::setIPv4(l, 127, 0, 0, 1);
  l.port = 0;  // 0: the well-known ports of the domain
  return l;
}

uint64_t wall_us() {
  return static_cast<uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch()).count());
}

class ParticipantImpl;

class WriterImpl final : public DdsWriter {
 public:
  WriterImpl(std::string topic, const CdrCodec &codec, fdds::DataWriter *writer)
      : topic_(std::move(topic)), codec_(codec), writer_(writer) {}
  bool write(const void *uorb_struct) override {
    CodecSample s{&codec_, const_cast<void *>(uorb_struct), DecodeError::None};
    const uint64_t t0 = wall_us();
    const bool ok = writer_->write(&s);
    const uint64_t dt = wall_us() - t0;
    uint32_t prev = stats_.max_write_us.load(std::memory_order_relaxed);
    const uint32_t dt32 = static_cast<uint32_t>(dt > UINT32_MAX ? UINT32_MAX : dt);
    while (dt32 > prev && !stats_.max_write_us.compare_exchange_weak(prev, dt32)) {
    }
    if (ok) {
      stats_.samples.fetch_add(1, std::memory_order_relaxed);
    } else {
      stats_.errors.fetch_add(1, std::memory_order_relaxed);
    }
    return ok;
  }
  int matched_readers() const override {
    fdds::PublicationMatchedStatus st;
    return writer_->get_publication_matched_status(st) == ReturnCode_t::RETCODE_OK ? st.current_count : 0;
  }
  const WriteStats &stats() const override { return stats_; }
  const std::string &topic() const override { return topic_; }
  fdds::DataWriter *raw() { return writer_; }

 private:
  std::string topic_;
  const CdrCodec &codec_;
  fdds::DataWriter *writer_;
  WriteStats stats_;
};

class ReaderImpl final : public DdsReader {
 public:
  ReaderImpl(std::string topic, const CdrCodec &codec, ReaderCallback cb, ParticipantImpl &owner)
      : topic_(std::move(topic)), codec_(codec), callback_(std::move(cb)), owner_(owner),
        buffer_((codec.uorb().uorb_size + 7) / 8) {}
  void on_data_available(fdds::DataReader *reader);
  int matched_writers() const override {
    fdds::SubscriptionMatchedStatus st;
    return reader_ != nullptr && reader_->get_subscription_matched_status(st) == ReturnCode_t::RETCODE_OK
               ? st.current_count
               : 0;
  }
  const std::string &topic() const override { return topic_; }
  void attach(fdds::DataReader *r) { reader_ = r; }
  fdds::DataReader *raw() { return reader_; }

 private:
  std::string topic_;
  const CdrCodec &codec_;
  ReaderCallback callback_;
  ParticipantImpl &owner_;
  std::vector<uint64_t> buffer_;  // the uORB struct, 8-byte aligned; only touched on the listener thread
  fdds::DataReader *reader_{nullptr};
};

class ParticipantImpl final : public DdsParticipant, public fdds::DomainParticipantListener {
 public:
  ~ParticipantImpl() override {
    // Endpoints are owned by their DdsWriter/DdsReader wrappers; whatever is left goes here.
    if (participant_ != nullptr) {
      participant_->set_listener(nullptr);
      participant_->delete_contained_entities();
      fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    }
  }

  omnindt::Status init(const ParticipantConfig &cfg) {
    auto *factory = fdds::DomainParticipantFactory::get_instance();
    const fdds::StatusMask mask = fdds::StatusMask::none();  // discovery callbacks only (not status masks)
    if (!cfg.xml_file.empty()) {
      if (factory->load_XML_profiles_file(cfg.xml_file) != ReturnCode_t::RETCODE_OK) {
        return omnindt::Status::failure("cannot load DDS profiles from " + cfg.xml_file);
      }
      participant_ = factory->create_participant_with_profile(cfg.domain_id, cfg.xml_profile, this, mask);
      if (participant_ == nullptr) {
        return omnindt::Status::failure("no participant profile '" + cfg.xml_profile + "' in " + cfg.xml_file +
                                        " (or it is invalid)");
      }
    } else {
      // A fresh QoS, not get_default_participant_qos(): an XML default profile from the
      // environment must not turn the loopback-only participant into a multicast one.
      fdds::DomainParticipantQos qos;
      qos.name(cfg.name);
      qos.transport().use_builtin_transports = false;
      auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
      udp->interfaceWhiteList.emplace_back("127.0.0.1");
      udp->maxInitialPeersRange = 32;  // participant ids probed on the static peer
      udp->non_blocking_send = true;
      qos.transport().user_transports.push_back(udp);
      if (cfg.shared_memory) {
        qos.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
      }
      qos.wire_protocol().builtin.initialPeersList.push_back(loopback_locator());
      qos.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(loopback_locator());
      participant_ = factory->create_participant(cfg.domain_id, qos, this, mask);
      if (participant_ == nullptr) {
        return omnindt::Status::failure("cannot create the loopback DDS participant on domain " +
                                        std::to_string(cfg.domain_id));
      }
    }
    domain_ = cfg.domain_id;
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    if (publisher_ == nullptr || subscriber_ == nullptr) {
      return omnindt::Status::failure("cannot create the DDS publisher/subscriber");
    }
    return omnindt::Status::success();
  }

  Expected<std::unique_ptr<DdsWriter>> create_writer(const std::string &topic, const CdrCodec &codec,
                                                     const QosSpec &spec) override {
    Expected<fdds::Topic *> found = topic_for(topic, codec);
    if (!found) return Expected<std::unique_ptr<DdsWriter>>::failure(found.error());
    fdds::Topic *t = found.value();
    fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
    q.reliability().kind = spec.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
    q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(0, 0);
    q.durability().kind = spec.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = spec.depth;
    q.data_sharing().off();
    q.publish_mode().kind = fdds::SYNCHRONOUS_PUBLISH_MODE;
    set_user_data(q.user_data(), codec.wire().type_hash);
    fdds::DataWriter *w = publisher_->create_datawriter(t, q, nullptr, fdds::StatusMask::none());
    if (w == nullptr) return Expected<std::unique_ptr<DdsWriter>>::failure("cannot create a DataWriter on " + topic);
    std::unique_ptr<DdsWriter> out = std::make_unique<OwnedWriter>(*this, topic, codec, w);
    return out;
  }

  Expected<std::unique_ptr<DdsReader>> create_reader(const std::string &topic, const CdrCodec &codec,
                                                     const QosSpec &spec, ReaderCallback callback) override {
    Expected<fdds::Topic *> found = topic_for(topic, codec);
    if (!found) return Expected<std::unique_ptr<DdsReader>>::failure(found.error());
    fdds::Topic *t = found.value();
    fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
    q.reliability().kind = spec.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
    q.durability().kind = spec.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = spec.depth;
    q.data_sharing().off();
    set_user_data(q.user_data(), codec.wire().type_hash);
    auto reader = std::make_unique<OwnedReader>(*this, topic, codec, std::move(callback));
    fdds::DataReader *r = subscriber_->create_datareader(t, q, reader.get(), fdds::StatusMask::data_available());
    if (r == nullptr) return Expected<std::unique_ptr<DdsReader>>::failure("cannot create a DataReader on " + topic);
    reader->attach(r);
    std::unique_ptr<DdsReader> out = std::move(reader);
    return out;
  }

  uint32_t type_mismatches() const override { return mismatches_.load(); }
  std::vector<std::string> take_mismatch_reports() override {
    std::lock_guard lock(mutex_);
    return std::exchange(reports_, {});
  }
  std::vector<RemoteParticipant> remote_participants() const override {
    std::lock_guard lock(mutex_);
    std::vector<RemoteParticipant> out;
    for (const auto &[guid, p] : participants_) out.push_back(p);
    return out;
  }
  std::vector<RemoteEndpoint> remote_endpoints() const override {
    std::lock_guard lock(mutex_);
    std::vector<RemoteEndpoint> out;
    for (const auto &[guid, e] : endpoints_) out.push_back(e);
    return out;
  }
  std::string announced_name() const override { return participant_->get_qos().name().to_string(); }
  int domain_id() const override { return domain_; }

  bool from_mismatched_writer(const fdds::InstanceHandle_t &writer) {
    std::lock_guard lock(mutex_);
    return mismatched_writers_.count(guid_key(rtps::iHandle2GUID(writer))) != 0;
  }

  // Discovery (Fast DDS threads).
  void on_participant_discovery(fdds::DomainParticipant *, rtps::ParticipantDiscoveryInfo &&info) override {
    std::lock_guard lock(mutex_);
    const std::string key = guid_key(info.info.m_guid);
    if (info.status == rtps::ParticipantDiscoveryInfo::REMOVED_PARTICIPANT ||
        info.status == rtps::ParticipantDiscoveryInfo::DROPPED_PARTICIPANT) {
      participants_.erase(key);
      return;
    }
    RemoteParticipant p;
    p.name = info.info.m_participantName.to_string();
    p.metatraffic_unicast = locator_strings(info.info.metatraffic_locators.unicast);
    p.metatraffic_multicast = locator_strings(info.info.metatraffic_locators.multicast);
    p.default_unicast = locator_strings(info.info.default_locators.unicast);
    p.default_multicast = locator_strings(info.info.default_locators.multicast);
    participants_[key] = std::move(p);
  }
  void on_subscriber_discovery(fdds::DomainParticipant *, rtps::ReaderDiscoveryInfo &&info) override {
    const bool gone = info.status == rtps::ReaderDiscoveryInfo::REMOVED_READER;
    endpoint_seen(info.info.guid(), info.info.topicName().to_string(), info.info.typeName().to_string(),
                  octets_to_string(info.info.m_qos.m_userData.data_vec()), false, gone);
  }
  void on_publisher_discovery(fdds::DomainParticipant *, rtps::WriterDiscoveryInfo &&info) override {
    const bool gone = info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER;
    endpoint_seen(info.info.guid(), info.info.topicName().to_string(), info.info.typeName().to_string(),
                  octets_to_string(info.info.m_qos.m_userData.data_vec()), true, gone);
  }

 private:
  // Endpoint wrappers that delete their Fast DDS entity (and nothing else) when dropped.
  class OwnedWriter final : public DdsWriter {
   public:
    OwnedWriter(ParticipantImpl &p, std::string topic, const CdrCodec &codec, fdds::DataWriter *w)
        : p_(p), impl_(std::move(topic), codec, w) {}
    ~OwnedWriter() override { p_.publisher_->delete_datawriter(impl_.raw()); }
    bool write(const void *s) override { return impl_.write(s); }
    int matched_readers() const override { return impl_.matched_readers(); }
    const WriteStats &stats() const override { return impl_.stats(); }
    const std::string &topic() const override { return impl_.topic(); }

   private:
    ParticipantImpl &p_;
    WriterImpl impl_;
  };
  class OwnedReader final : public DdsReader, public fdds::DataReaderListener {
   public:
    OwnedReader(ParticipantImpl &p, std::string topic, const CdrCodec &codec, ReaderCallback cb)
        : p_(p), impl_(std::move(topic), codec, std::move(cb), p) {}
    ~OwnedReader() override {
      if (impl_.raw() != nullptr) {
        impl_.raw()->set_listener(nullptr);
        p_.subscriber_->delete_datareader(impl_.raw());
      }
    }
    void on_data_available(fdds::DataReader *r) override { impl_.on_data_available(r); }
    int matched_writers() const override { return impl_.matched_writers(); }
    const std::string &topic() const override { return impl_.topic(); }
    void attach(fdds::DataReader *r) { impl_.attach(r); }

   private:
    ParticipantImpl &p_;
    ReaderImpl impl_;
  };

  static std::string guid_key(const rtps::GUID_t &g) {
    std::ostringstream s;
    s << g;
    return s.str();
  }

  static void set_user_data(fdds::UserDataQosPolicy &policy, const char *type_hash) {
    const std::string text = user_data_for_hash(type_hash);
    policy.data_vec(std::vector<rtps::octet>(text.begin(), text.end()));
  }

  Expected<fdds::Topic *> topic_for(const std::string &name, const CdrCodec &codec) {
    std::lock_guard lock(mutex_);
    if (auto it = topics_.find(name); it != topics_.end()) {
      if (it->second->get_type_name() != codec.wire().dds_type) {
        return Expected<fdds::Topic *>::failure("topic " + name + " is already used with type " +
                                                it->second->get_type_name());
      }
      return it->second;
    }
    const std::string type_name = codec.wire().dds_type;
    if (!registered_.count(type_name)) {
      fdds::TypeSupport ts(new MappedTopicType(codec.wire()));
      if (ts.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
        return Expected<fdds::Topic *>::failure("cannot register type " + type_name);
      }
      registered_.insert(type_name);
    }
    fdds::Topic *t = participant_->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) {
      return Expected<fdds::Topic *>::failure("cannot create topic " + name);
    }
    topics_[name] = t;
    topic_hash_[name] = codec.wire().type_hash;
    return t;
  }

  void endpoint_seen(const rtps::GUID_t &guid, const std::string &topic, const std::string &type,
                     const std::string &user_data, bool is_writer, bool gone) {
    std::lock_guard lock(mutex_);
    const std::string key = guid_key(guid);
    if (gone) {
      endpoints_.erase(key);
      mismatched_writers_.erase(key);
      return;
    }
    const auto ours = topic_hash_.find(topic);
    if (ours == topic_hash_.end()) return;  // not one of our topics
    RemoteEndpoint e{topic, type, type_hash_from_user_data(user_data), is_writer};
    const bool mismatch = !e.type_hash.empty() && e.type_hash != ours->second;
    if (mismatch && !endpoints_.count(key)) {
      mismatches_.fetch_add(1);
      reports_.push_back(std::string("type mismatch on ") + topic + ": remote " + (is_writer ? "writer" : "reader") +
                         " announces " + e.type_hash + ", ours is " + ours->second);
      if (is_writer) mismatched_writers_.insert(key);
    }
    endpoints_[key] = std::move(e);
  }

  fdds::DomainParticipant *participant_{nullptr};
  fdds::Publisher *publisher_{nullptr};
  fdds::Subscriber *subscriber_{nullptr};
  int domain_{0};
  mutable std::mutex mutex_;
  std::map<std::string, fdds::Topic *> topics_;
  std::map<std::string, std::string> topic_hash_;
  std::set<std::string> registered_;
  std::map<std::string, RemoteParticipant> participants_;
  std::map<std::string, RemoteEndpoint> endpoints_;
  std::set<std::string> mismatched_writers_;
  std::vector<std::string> reports_;
  std::atomic<uint32_t> mismatches_{0};
};

void ReaderImpl::on_data_available(fdds::DataReader *reader) {
  fdds::SampleInfo info;
  for (;;) {
    CodecSample s{&codec_, buffer_.data(), DecodeError::None};
    if (reader->take_next_sample(&s, &info) != ReturnCode_t::RETCODE_OK) break;
    if (!info.valid_data) continue;
    SampleMeta meta;
    meta.error = s.error;
    meta.type_mismatch = owner_.from_mismatched_writer(info.publication_handle);
    callback_(buffer_.data(), meta);
  }
}

}  // namespace

Expected<std::unique_ptr<DdsParticipant>> DdsParticipant::create(const ParticipantConfig &config) {
  if (config.domain_id < 0 || config.domain_id > 232) {
    return Expected<std::unique_ptr<DdsParticipant>>::failure("DDS domain id " + std::to_string(config.domain_id) +
                                                              " out of 0..232");
  }
  auto p = std::make_unique<ParticipantImpl>();
  if (omnindt::Status started = p->init(config); !started) {
    return Expected<std::unique_ptr<DdsParticipant>>::failure(started.error());
  }
  // No intra-process shortcut: Fast DDS would otherwise run an in-process reader's listener on the
  // writer's thread, so a stuck reader in the same process could block the bridge. Set after the
  // XML is loaded, which may carry its own library settings.
  eprosima::fastrtps::LibrarySettingsAttributes library;
  library.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
  eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(library);
  std::unique_ptr<DdsParticipant> out = std::move(p);
  return out;
}

}  // namespace omnindt::dds
