#pragma once
// The bridge's topic table (ROMFS/dds/dds_topics.yaml, like PX4's dds_topics.yaml), read with
// yaml-cpp when the bridge starts. Every entry is checked at load: the uORB topic exists, the
// wire type is a generated one, the field mapping between them is sound (CdrCodec), names are
// unique, rates and depths are in range, and no key is misspelt. Errors name the entry.
//
//   publications:            # vehicle -> companion, wire rt/[<ns>/]fmu/out/<name>
//     - topic: vehicle_status          # uORB topic
//       type: px4_msgs/msg/VehicleStatus
//       rate_limit: 10                  # Hz, 0 or absent: every sample
//       qos: state                      # telemetry | state
//       depth: 1                        # optional, KEEP_LAST depth (default per qos class)
//       instance: 0                     # optional uORB instance
//       name: vehicle_status            # optional wire name (default: the topic)
//       drop: [failure_detector_status] # optional: wire fields not taken from ours
//       fill: {vehicle_type: 1, system_id: param DDS_SYS_ID}   # optional: values of wire fields
//   subscriptions:           # companion -> vehicle, wire rt/[<ns>/]fmu/in/<name>
//     - topic: trajectory_setpoint      # wire name
//       uorb: offboard_trajectory_setpoint   # uORB topic it is published to (default: topic)
//       type: px4_msgs/msg/TrajectorySetpoint
//       check: trajectory_setpoint      # the inbound rules (InboundChecks.hpp)
//       rate_limit: 100                 # Hz, samples above it are refused
//       qos: command
//
// QoS classes (what a ROS 2 node should ask for is in the README):
//   telemetry  best effort, transient local, keep last 1   (rclcpp::SensorDataQoS() matches)
//   state      reliable, transient local, keep last 1     (late joiners get the latest)
//   command    reliable, volatile, keep last 8            (inbound; a default rclcpp publisher matches)

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "dds/CdrCodec.hpp"
#include "dds/DdsParticipant.hpp"
#include "dds/InboundChecks.hpp"

struct orb_metadata;

namespace omnindt::dds {

enum class QosClass : uint8_t { Telemetry, State, Command };
const char *to_string(QosClass c);
QosSpec default_qos(QosClass c);

struct TopicEntry {
  std::string topic;      // uORB topic read (publications) or written (subscriptions)
  std::string wire_name;  // the last part of rt/[ns/]fmu/out|in/<wire_name>
  const orb_metadata *meta{nullptr};
  uint8_t instance{0};
  const MessageDesc *wire{nullptr};
  double rate_limit_hz{0};
  QosClass qos_class{QosClass::Telemetry};
  QosSpec qos;
  MappingOptions mapping;                                   // fill values resolved (params: 0)
  std::vector<std::pair<std::string, std::string>> fill_params;  // wire field -> parameter name
  InboundCheck check{InboundCheck::VehicleCommand};         // subscriptions only
  std::shared_ptr<const CdrCodec> codec;                    // with the fill values of `mapping`
};

struct TopicTable {
  std::vector<TopicEntry> publications;
  std::vector<TopicEntry> subscriptions;
};

Expected<TopicTable> parse_topic_table(const std::string &yaml_text, const std::string &origin = "dds_topics.yaml");
Expected<TopicTable> load_topic_table(const std::string &path);

// "rt/fmu/out/vehicle_status" or "rt/<ns>/fmu/out/vehicle_status".
std::string wire_topic(const std::string &ns, bool outbound, const std::string &name);
// ROS 2 namespace rules (letters, digits, '_', segments separated by '/', no leading digit);
// empty is valid (no namespace). A leading '/' is accepted and dropped.
Expected<std::string> normalize_namespace(const std::string &ns);

}  // namespace omnindt::dds
