#include "dds/BareFastdds.hpp"

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <cstring>
#include <vector>

#include "dds/FastddsgenRegistry.hpp"

namespace omnindt::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;

class Writer final : public BareWriter {
 public:
  Writer(fdds::Publisher *pub, fdds::DataWriter *w, fdds::TopicDataType *type, void *sample)
      : pub_(pub), w_(w), type_(type), sample_(sample) {}
  ~Writer() override {
    pub_->delete_datawriter(w_);
    type_->deleteData(sample_);
  }
  bool write(uint64_t timestamp) override {
    std::memcpy(sample_, &timestamp, sizeof timestamp);  // m_timestamp, the first member (checked at creation)
    return w_->write(sample_);
  }
  int matched_readers() const override {
    fdds::PublicationMatchedStatus st;
    return w_->get_publication_matched_status(st) == ReturnCode_t::RETCODE_OK ? st.current_count : 0;
  }

 private:
  fdds::Publisher *pub_;
  fdds::DataWriter *w_;
  fdds::TopicDataType *type_;
  void *sample_;
};

class Participant final : public BareParticipant {
 public:
  ~Participant() override {
    if (p_ != nullptr) {
      p_->delete_contained_entities();
      fdds::DomainParticipantFactory::get_instance()->delete_participant(p_);
    }
  }
  omnindt::Status init(int domain) {
    fdds::DomainParticipantQos qos;
    qos.name("bare_fastdds");
    qos.transport().use_builtin_transports = false;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    udp->maxInitialPeersRange = 32;
    qos.transport().user_transports.push_back(udp);
    qos.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
    eprosima::fastrtps::rtps::Locator_t l;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(l, 127, 0, 0, 1);
    qos.wire_protocol().builtin.initialPeersList.push_back(l);
    qos.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(l);
    p_ = fdds::DomainParticipantFactory::get_instance()->create_participant(domain, qos);
    if (p_ == nullptr) return omnindt::Status::failure("cannot create the bare participant");
    pub_ = p_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    if (pub_ == nullptr) return omnindt::Status::failure("cannot create the bare publisher");
    return omnindt::Status::success();
  }
  Expected<std::unique_ptr<BareWriter>> writer(const std::string &topic, const std::string &ros_type,
                                               const QosSpec &spec) override {
    using Result = Expected<std::unique_ptr<BareWriter>>;
    const FastddsgenType *ft = nullptr;
    for (const FastddsgenType &t : fastddsgen_types()) {
      if (t.ros_type == ros_type) ft = &t;
    }
    if (ft == nullptr) return Result::failure("no fastddsgen type " + ros_type);
    fdds::TypeSupport ts(ft->make().release());
    ts.register_type(p_);
    fdds::Topic *t = p_->create_topic(topic, ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
    q.reliability().kind = spec.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
    q.durability().kind = spec.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = spec.depth;
    fdds::DataWriter *w = pub_->create_datawriter(t, q);
    if (w == nullptr) return Result::failure("cannot create a bare writer on " + topic);
    fdds::TopicDataType *type = ts.get();
    void *sample = type->createData();
    // The timestamp is the object's first member: prove it on this type before relying on it.
    const uint64_t probe = 0x1122334455667788ULL;
    std::memcpy(sample, &probe, sizeof probe);
    eprosima::fastrtps::rtps::SerializedPayload_t payload(type->m_typeSize);
    type->serialize(sample, &payload);
    if (payload.length < 12 || std::memcmp(payload.data + 4, &probe, sizeof probe) != 0) {
      type->deleteData(sample);
      return Result::failure(ros_type + ": timestamp is not the first member of the fastddsgen object");
    }
    std::unique_ptr<BareWriter> out = std::make_unique<Writer>(pub_, w, type, sample);
    return out;
  }

 private:
  fdds::DomainParticipant *p_{nullptr};
  fdds::Publisher *pub_{nullptr};
};

}  // namespace

Expected<std::unique_ptr<BareParticipant>> BareParticipant::create(int domain_id) {
  auto p = std::make_unique<Participant>();
  if (omnindt::Status started = p->init(domain_id); !started) {
    return Expected<std::unique_ptr<BareParticipant>>::failure(started.error());
  }
  std::unique_ptr<BareParticipant> out = std::move(p);
  return out;
}

}  // namespace omnindt::dds
