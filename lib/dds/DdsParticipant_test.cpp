// The Fast DDS adapter between real participants (run inside test/support/dds_netns.sh: own
// network namespace, distinct domain ids per test). Peers on the other side are plain Fast DDS
// with fastddsgen types, as a non-ROS companion program would be.
#include "dds/DdsParticipant.hpp"

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <thread>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "px4_msgs/VehicleCommandPubSubTypes.h"
#include "px4_msgs/VehicleOdometryPubSubTypes.h"
#include "uorb/topics/vehicle_command.hpp"
#include "uorb/topics/vehicle_odometry.hpp"

namespace omnindt::dds {
namespace {

namespace fdds = eprosima::fastdds::dds;
using namespace std::chrono_literals;

template <class Pred>
bool eventually(Pred p, std::chrono::milliseconds timeout = 5000ms) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (p()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return p();
}

CdrCodec codec_for(const char *uorb, const char *wire) {
  auto c = CdrCodec::create(*find_uorb_message(uorb), find_message(wire));
  EXPECT_TRUE(c.ok()) << c.error();
  return std::move(c.value());
}

std::unique_ptr<DdsParticipant> participant(int domain, const std::string &name = "omnindt_test") {
  ParticipantConfig cfg;
  cfg.domain_id = domain;
  cfg.name = name;
  auto p = DdsParticipant::create(cfg);
  EXPECT_TRUE(p.ok()) << p.error();
  return std::move(p.value());
}

// A plain Fast DDS participant with fastddsgen types, loopback-only like ours.
class RawPeer {
 public:
  explicit RawPeer(int domain, bool data_sharing_transport = true) {
    fdds::DomainParticipantQos qos;
    qos.name("raw_peer");
    qos.transport().use_builtin_transports = false;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    udp->maxInitialPeersRange = 32;
    qos.transport().user_transports.push_back(udp);
    if (data_sharing_transport) {
      qos.transport().user_transports.push_back(std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
    }
    eprosima::fastrtps::rtps::Locator_t l;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(l, 127, 0, 0, 1);
    qos.wire_protocol().builtin.initialPeersList.push_back(l);
    qos.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(l);
    p_ = fdds::DomainParticipantFactory::get_instance()->create_participant(domain, qos);
    pub_ = p_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    sub_ = p_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  }
  ~RawPeer() {
    p_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(p_);
  }
  fdds::Topic *topic(const std::string &name, fdds::TopicDataType *type) {
    fdds::TypeSupport ts(type);
    ts.register_type(p_);
    return p_->create_topic(name, ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  }
  fdds::Publisher *pub_{nullptr};
  fdds::Subscriber *sub_{nullptr};
  fdds::DomainParticipant *p_{nullptr};
};

TEST(DdsParticipant, LoopbackParticipantAnnouncesOnlyLoopbackAndSharedMemory) {
  auto a = participant(151, "vehicle");
  auto b = participant(151, "observer");
  ASSERT_TRUE(eventually([&] { return !b->remote_participants().empty(); })) << "no discovery on 127.0.0.1";
  const RemoteParticipant r = b->remote_participants().front();
  EXPECT_EQ(r.name, "vehicle");
  ASSERT_FALSE(r.metatraffic_unicast.empty());
  EXPECT_TRUE(r.metatraffic_multicast.empty()) << "no multicast discovery";
  EXPECT_TRUE(r.default_multicast.empty());
  bool shm = false;
  for (const auto &list : {r.metatraffic_unicast, r.default_unicast}) {
    for (const std::string &loc : list) {
      if (loc.rfind("SHM:", 0) == 0) {
        shm = true;
        continue;
      }
      EXPECT_EQ(loc.rfind("UDPv4:127.0.0.1:", 0), 0u) << "announces " << loc;
    }
  }
  EXPECT_TRUE(shm) << "shared memory is offered for data";
}

// What a ROS 2 node on the companion is: a participant with Fast DDS's defaults (multicast
// discovery, every interface). It finds the loopback-only vehicle through the vehicle's unicast
// announcements to 127.0.0.1, and they exchange data.
TEST(DdsParticipant, ADefaultParticipantOnTheSameMachineFindsTheLoopbackOne) {
  auto vehicle = participant(158, "vehicle");
  fdds::DomainParticipant *ros_like =
      fdds::DomainParticipantFactory::get_instance()->create_participant(158, fdds::PARTICIPANT_QOS_DEFAULT);
  ASSERT_NE(ros_like, nullptr);
  const CdrCodec codec = codec_for("vehicle_odometry", "px4_msgs/msg/VehicleOdometry");
  auto writer = vehicle->create_writer("rt/fmu/out/vehicle_odometry", codec, QosSpec{false, true, 1});
  ASSERT_TRUE(writer.ok());
  fdds::TypeSupport ts(new px4_msgs::msg::VehicleOdometryPubSubType());
  ts.register_type(ros_like);
  fdds::Topic *t = ros_like->create_topic("rt/fmu/out/vehicle_odometry", ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  fdds::Subscriber *sub = ros_like->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
  rq.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
  fdds::DataReader *r = sub->create_datareader(t, rq);
  ASSERT_TRUE(eventually([&] { return writer.value()->matched_readers() == 1; }, 10000ms));
  vehicle_odometry_s o{};
  o.timestamp = 99;
  px4_msgs::msg::VehicleOdometry got;
  fdds::SampleInfo info;
  EXPECT_TRUE(eventually([&] {
    writer.value()->write(&o);
    return r->take_next_sample(&got, &info) == ReturnCode_t::RETCODE_OK;
  }));
  EXPECT_EQ(got.timestamp(), 99u);
  ros_like->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(ros_like);
}

TEST(DdsParticipant, RefusesDomainIdsOutsideTheDdsRange) {
  ParticipantConfig cfg;
  cfg.domain_id = 233;
  EXPECT_FALSE(DdsParticipant::create(cfg).ok());
  cfg.domain_id = -1;
  EXPECT_FALSE(DdsParticipant::create(cfg).ok());
}

TEST(DdsParticipant, WriterAndReaderExchangeSamplesAndAnnounceTheTypeHash) {
  auto a = participant(152);
  auto b = participant(152);
  const CdrCodec codec = codec_for("vehicle_odometry", "px4_msgs/msg/VehicleOdometry");
  std::atomic<int> got{0};
  vehicle_odometry_s last{};
  std::mutex m;
  auto reader = b->create_reader("rt/fmu/out/vehicle_odometry", codec, QosSpec{true, true, 1},
                                 [&](const void *s, const SampleMeta &meta) {
                                   EXPECT_EQ(meta.error, DecodeError::None);
                                   std::lock_guard l(m);
                                   std::memcpy(&last, s, sizeof last);
                                   ++got;
                                 });
  ASSERT_TRUE(reader.ok()) << reader.error();
  auto writer = a->create_writer("rt/fmu/out/vehicle_odometry", codec, QosSpec{true, true, 1});
  ASSERT_TRUE(writer.ok()) << writer.error();
  ASSERT_TRUE(eventually([&] { return writer.value()->matched_readers() == 1; }));
  vehicle_odometry_s o{};
  o.timestamp = 42;
  o.position[2] = -1.5f;
  o.pose_frame = 1;
  ASSERT_TRUE(writer.value()->write(&o));
  ASSERT_TRUE(eventually([&] { return got.load() >= 1; }));
  {
    std::lock_guard l(m);
    EXPECT_EQ(last.timestamp, 42u);
    EXPECT_EQ(last.position[2], -1.5f);
  }
  std::vector<RemoteEndpoint> seen;
  ASSERT_TRUE(eventually([&] {
    seen = b->remote_endpoints();
    return !seen.empty();
  }));
  EXPECT_EQ(seen.front().topic, "rt/fmu/out/vehicle_odometry");
  EXPECT_EQ(seen.front().type_name, "px4_msgs::msg::dds_::VehicleOdometry_");
  EXPECT_EQ(seen.front().type_hash, codec.wire().type_hash) << "USER_DATA carries typehash=RIHS01_...;";
  EXPECT_EQ(b->type_mismatches(), 0u);
  EXPECT_EQ(type_hash_from_user_data("x;typehash=RIHS01_ab;y"), "RIHS01_ab");
  EXPECT_EQ(type_hash_from_user_data("nothing"), "");
}

TEST(DdsParticipant, InteroperatesWithFastddsgenTypesBothWays) {
  auto ours = participant(153);
  RawPeer peer(153);
  const CdrCodec codec = codec_for("vehicle_command", "px4_msgs/msg/VehicleCommand");
  // fastddsgen writer -> our reader
  std::atomic<int> got{0};
  vehicle_command_s received{};
  auto reader = ours->create_reader("rt/fmu/in/vehicle_command", codec, QosSpec{true, false, 8},
                                    [&](const void *s, const SampleMeta &) {
                                      std::memcpy(&received, s, sizeof received);
                                      ++got;
                                    });
  ASSERT_TRUE(reader.ok());
  auto *type = new px4_msgs::msg::VehicleCommandPubSubType();
  fdds::Topic *in = peer.topic("rt/fmu/in/vehicle_command", type);
  fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
  wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  fdds::DataWriter *w = peer.pub_->create_datawriter(in, wq);
  fdds::PublicationMatchedStatus st;
  ASSERT_TRUE(eventually([&] {
    return reader.value()->matched_writers() == 1 && w->get_publication_matched_status(st) == ReturnCode_t::RETCODE_OK &&
           st.current_count == 1;
  }));
  px4_msgs::msg::VehicleCommand cmd;
  cmd.command(31010);
  cmd.param1(1.f);
  cmd.param5(2.5);
  cmd.source_component(300);
  cmd.from_external(true);
  ASSERT_TRUE(w->write(&cmd));
  ASSERT_TRUE(eventually([&] { return got.load() == 1; }));
  EXPECT_EQ(received.command, 31010u);
  EXPECT_EQ(received.param5, 2.5);
  EXPECT_EQ(received.source_component, 300);
  EXPECT_TRUE(received.from_external);
  // our writer -> fastddsgen reader
  const CdrCodec odom = codec_for("vehicle_odometry", "px4_msgs/msg/VehicleOdometry");
  auto writer = ours->create_writer("rt/fmu/out/vehicle_odometry", odom, QosSpec{false, true, 1});
  ASSERT_TRUE(writer.ok());
  fdds::Topic *out = peer.topic("rt/fmu/out/vehicle_odometry", new px4_msgs::msg::VehicleOdometryPubSubType());
  fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
  rq.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;  // what rclcpp::SensorDataQoS() asks for
  rq.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  fdds::DataReader *r = peer.sub_->create_datareader(out, rq);
  ASSERT_TRUE(eventually([&] { return writer.value()->matched_readers() == 1; }));
  vehicle_odometry_s o{};
  o.timestamp = 7;
  o.q[0] = 1.f;
  o.velocity_frame = 3;
  px4_msgs::msg::VehicleOdometry theirs;
  fdds::SampleInfo info;
  ASSERT_TRUE(eventually([&] {
    writer.value()->write(&o);
    return r->take_next_sample(&theirs, &info) == ReturnCode_t::RETCODE_OK;
  }));
  EXPECT_EQ(theirs.timestamp(), 7u);
  EXPECT_EQ(theirs.q()[0], 1.f);
  EXPECT_EQ(theirs.velocity_frame(), 3);
}

TEST(DdsParticipant, RemoteEndpointWithAnotherTypeHashIsCountedAndFlagged) {
  auto ours = participant(154);
  RawPeer peer(154);
  const CdrCodec codec = codec_for("vehicle_command", "px4_msgs/msg/VehicleCommand");
  std::atomic<int> flagged{0}, got{0};
  auto reader = ours->create_reader("rt/fmu/in/vehicle_command", codec, QosSpec{true, false, 8},
                                    [&](const void *, const SampleMeta &m) {
                                      ++got;
                                      if (m.type_mismatch) ++flagged;
                                    });
  ASSERT_TRUE(reader.ok());
  fdds::Topic *t = peer.topic("rt/fmu/in/vehicle_command", new px4_msgs::msg::VehicleCommandPubSubType());
  fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
  wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  const std::string other = "typehash=RIHS01_" + std::string(64, '0') + ";";
  wq.user_data().data_vec(std::vector<eprosima::fastrtps::rtps::octet>(other.begin(), other.end()));
  fdds::DataWriter *w = peer.pub_->create_datawriter(t, wq);
  ASSERT_TRUE(eventually([&] { return ours->type_mismatches() == 1; }));
  const auto reports = ours->take_mismatch_reports();
  ASSERT_EQ(reports.size(), 1u);
  EXPECT_NE(reports[0].find("rt/fmu/in/vehicle_command"), std::string::npos) << reports[0];
  EXPECT_NE(reports[0].find(codec.wire().type_hash), std::string::npos);
  px4_msgs::msg::VehicleCommand cmd;
  fdds::PublicationMatchedStatus st;
  ASSERT_TRUE(eventually([&] {
    return reader.value()->matched_writers() == 1 && w->get_publication_matched_status(st) == ReturnCode_t::RETCODE_OK &&
           st.current_count == 1;
  }));
  ASSERT_TRUE(w->write(&cmd));
  ASSERT_TRUE(eventually([&] { return got.load() == 1; }));
  EXPECT_EQ(flagged.load(), 1) << "the sample is marked so the bridge can refuse it";
}

constexpr const char *kProbeXml = R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>probe_udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="omnindt_probe">
      <rtps>
        <name>xml_probe_participant</name>
        <useBuiltinTransports>false</useBuiltinTransports>
        <userTransports><transport_id>probe_udp</transport_id></userTransports>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>127.0.0.1</address><port>17555</port></udpv4></locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator><udpv4><address>127.0.0.1</address></udpv4></locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
)";

TEST(DdsParticipant, XmlProfileReallyApplies) {
  const std::string path = ::testing::TempDir() + "/omnindt_probe_profile.xml";
  std::ofstream(path) << kProbeXml;
  ParticipantConfig cfg;
  cfg.domain_id = 155;
  cfg.xml_file = path;
  cfg.xml_profile = "omnindt_probe";
  auto xml = DdsParticipant::create(cfg);
  ASSERT_TRUE(xml.ok()) << xml.error();
  EXPECT_EQ(xml.value()->announced_name(), "xml_probe_participant");
  // What a peer sees is what the XML says: the name and its fixed discovery port.
  auto observer = participant(155, "observer");
  std::vector<RemoteParticipant> seen;
  ASSERT_TRUE(eventually([&] {
    seen = observer->remote_participants();
    return !seen.empty();
  }));
  EXPECT_EQ(seen.front().name, "xml_probe_participant");
  ASSERT_EQ(seen.front().metatraffic_unicast.size(), 1u);
  EXPECT_EQ(seen.front().metatraffic_unicast.front(), "UDPv4:127.0.0.1:17555");
}

TEST(DdsParticipant, XmlProblemsAreRefusedWithTheReason) {
  ParticipantConfig cfg;
  cfg.domain_id = 156;
  cfg.xml_file = "/nonexistent/profile.xml";
  cfg.xml_profile = "x";
  auto missing = DdsParticipant::create(cfg);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().find("/nonexistent/profile.xml"), std::string::npos);
  const std::string path = ::testing::TempDir() + "/omnindt_probe_profile2.xml";
  std::ofstream(path) << kProbeXml;
  cfg.xml_file = path;
  cfg.xml_profile = "no_such_profile";
  auto unknown = DdsParticipant::create(cfg);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().find("no_such_profile"), std::string::npos);
}

// Writes `n` samples at ~2 kHz; the longest write() in microseconds and how many took > 20 ms.
struct WriteTimes {
  double worst_us{0.0};
  int over_20ms{0};  // writes that took longer than 20 ms
};
template <typename Write>
WriteTimes time_writes(int n, Write write) {
  WriteTimes times;
  for (int i = 0; i < n; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    write(i);
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    times.worst_us = std::max(times.worst_us, us);
    times.over_20ms += us > 20000.0;
    std::this_thread::sleep_for(500us);
  }
  return times;
}


// A companion whose process is frozen (SIGSTOP: swapped out, in a debugger, hung): it matched our
// writers, then acknowledges nothing. The reader is the worst case for a writer: reliable,
// transient-local, keeps everything, data-sharing allowed. Runs in a child process so that its
// participant's threads really stop.
pid_t start_frozen_reader(int domain, int ready_fd) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  {
    RawPeer peer(domain);
    fdds::Topic *t = peer.topic("rt/fmu/out/vehicle_odometry", new px4_msgs::msg::VehicleOdometryPubSubType());
    fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
    rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    rq.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
    rq.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
    rq.resource_limits().max_samples = 16;
    rq.resource_limits().max_samples_per_instance = 16;
    fdds::DataReader *r = peer.sub_->create_datareader(t, rq);
    const char ok = 1;
    if (write(ready_fd, &ok, 1) != 1) _exit(1);
    // The application takes samples by loan (zero-copy, as a plain type allows) and then hangs
    // holding them: the loans pin the writers' data-sharing pool.
    std::vector<std::pair<fdds::LoanableSequence<px4_msgs::msg::VehicleOdometry>, fdds::SampleInfoSeq>> held(16);
    size_t n = 0;
    for (;;) {
      if (n < held.size() && r->take(held[n].first, held[n].second, 1) == ReturnCode_t::RETCODE_OK) ++n;
      std::this_thread::sleep_for(1ms);
    }
  }
}

TEST(DdsParticipant, StalledReaderNeverBlocksTheWriter) {
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t child = start_frozen_reader(157, fds[1]);
  ASSERT_GT(child, 0);
  char ready = 0;
  ASSERT_EQ(read(fds[0], &ready, 1), 1);
  auto ours = participant(157);
  const CdrCodec codec = codec_for("vehicle_odometry", "px4_msgs/msg/VehicleOdometry");
  auto writer = ours->create_writer("rt/fmu/out/vehicle_odometry", codec, QosSpec{true, true, 1});
  ASSERT_TRUE(writer.ok());
  // Negative control: a plain fastddsgen writer that wants every sample delivered (reliable,
  // KEEP_ALL, 16 samples) waits max_blocking_time (100 ms) in each write() once the frozen reader
  // stops acknowledging. Data-sharing, which Fast DDS turns on by itself for this bounded type,
  // did not block write() here with KEEP_LAST in any combination tried (2.9.1); the bridge turns
  // it off anyway (no pool shared with a reader, no /dev/shm segment per writer).
  RawPeer plain_peer(157);
  fdds::Topic *t = plain_peer.topic("rt/fmu/out/vehicle_odometry", new px4_msgs::msg::VehicleOdometryPubSubType());
  fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
  wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  wq.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
  wq.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  wq.resource_limits().max_samples = 16;
  wq.resource_limits().max_samples_per_instance = 16;
  fdds::DataWriter *plain = plain_peer.pub_->create_datawriter(t, wq);
  fdds::PublicationMatchedStatus st;
  // Both writers see the companion (and each other's peer reader count stays 1: no other reader).
  ASSERT_TRUE(eventually([&] {
    return writer.value()->matched_readers() == 1 && plain->get_publication_matched_status(st) == ReturnCode_t::RETCODE_OK &&
           st.current_count == 1;
  }, 10000ms));
  // The reader is alive and taking samples when it stalls: it holds loans of the first ones.
  vehicle_odometry_s o{};
  for (int i = 0; i < 20; ++i) {
    o.timestamp = static_cast<uint64_t>(i);
    writer.value()->write(&o);
    std::this_thread::sleep_for(2ms);
  }
  std::this_thread::sleep_for(200ms);
  ASSERT_EQ(kill(child, SIGSTOP), 0);
  const WriteTimes bridge_times = time_writes(2000, [&](int i) {
    o.timestamp = static_cast<uint64_t>(i);
    writer.value()->write(&o);
  });
  px4_msgs::msg::VehicleOdometry sample;
  int plain_refused = 0;
  const WriteTimes plain_times = time_writes(20, [&](int i) {
    sample.timestamp(static_cast<uint64_t>(i));
    if (!plain->write(&sample)) ++plain_refused;
  });
  const double plain_worst = plain_times.worst_us;
  kill(child, SIGKILL);
  waitpid(child, nullptr, 0);
  std::printf("longest write() against a frozen reader: plain Fast DDS %.0f us (%d of 20 refused, %d over 20 ms), "
              "bridge writer %.0f us (%d of 2000 over 20 ms)\n",
              plain_worst, plain_refused, plain_times.over_20ms, bridge_times.worst_us, bridge_times.over_20ms);
  EXPECT_GT(plain_worst, 50000.0) << "the negative control must block (max_blocking_time 100 ms)";
  EXPECT_GT(plain_refused, 0);
  EXPECT_GT(plain_times.over_20ms, 2) << "the negative control must fail the bridge's bound below";
  // The bridge writer never waits on the reader's acknowledgements. What it cannot avoid: a
  // reader frozen while it holds its shared-memory port's interprocess mutex (a window of a few
  // instructions, hit in about one run in four under load) makes the writer's push wait for the
  // lock timeout that Fast DDS compiles into its Boost.Interprocess (1000 ms), after which the
  // port is dropped. Seen: exactly 2 writes of 2000 above 20 ms, the longest 1.0013 s.
  EXPECT_LE(bridge_times.over_20ms, 2) << "the bridge writer waited on a frozen reader";
  EXPECT_LT(bridge_times.worst_us, 1.2e6) << "longer than Fast DDS's interprocess lock timeout";
  EXPECT_EQ(writer.value()->stats().errors.load(), 0u);
}

}  // namespace
}  // namespace omnindt::dds
