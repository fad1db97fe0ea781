// The topic table: the shipped ROMFS/dds/dds_topics.yaml loads with every mapping sound, and a
// table with a mistake is refused naming the entry and the mistake.
#include "dds/TopicTable.hpp"

#include <gtest/gtest.h>

#include <string>

#include "uorb/orb_metadata.hpp"

namespace omnindt::dds {
namespace {

const TopicEntry *find(const std::vector<TopicEntry> &list, const std::string &wire) {
  for (const TopicEntry &e : list) {
    if (e.wire_name == wire) return &e;
  }
  return nullptr;
}

TEST(TopicTable, TheShippedTableLoadsAndEveryTopicMapsCleanly) {
  auto t = load_topic_table(OMNINDT_DDS_TOPICS);
  ASSERT_TRUE(t.ok()) << t.error();
  const TopicTable &table = t.value();
  EXPECT_GE(table.publications.size(), 10u);
  EXPECT_GE(table.subscriptions.size(), 5u);
  for (const char *wire : {"vehicle_odometry", "vehicle_status", "ndt_mission_status", "thickness_measurement",
                           "timesync_status", "dds_bridge_status"}) {
    EXPECT_NE(find(table.publications, wire), nullptr) << wire;
  }
  for (const char *wire : {"vehicle_visual_odometry", "trajectory_setpoint", "offboard_control_mode", "vehicle_command"}) {
    EXPECT_NE(find(table.subscriptions, wire), nullptr) << wire;
  }
  const TopicEntry *status = find(table.publications, "vehicle_status");
  EXPECT_STREQ(status->wire->ros_type, "px4_msgs/msg/VehicleStatus");
  EXPECT_EQ(status->qos, (QosSpec{true, true, 1}));
  ASSERT_EQ(status->fill_params.size(), 1u);
  EXPECT_EQ(status->fill_params[0].second, "DDS_SYS_ID");
  const TopicEntry *odom = find(table.publications, "vehicle_odometry");
  EXPECT_EQ(odom->qos, (QosSpec{false, true, 1})) << "telemetry: best effort";
  EXPECT_EQ(odom->rate_limit_hz, 100.0);
  const TopicEntry *measurements = find(table.publications, "thickness_measurement");
  EXPECT_EQ(measurements->qos.depth, 16);
  EXPECT_STREQ(measurements->wire->ros_type, "omnindt_msgs/msg/ThicknessMeasurement");
  const TopicEntry *sp = find(table.subscriptions, "trajectory_setpoint");
  EXPECT_STREQ(sp->meta->o_name, "offboard_trajectory_setpoint") << "inbound setpoints go to the offboard topic";
  EXPECT_EQ(sp->check, InboundCheck::TrajectorySetpoint);
  EXPECT_TRUE(sp->qos.reliable);
  for (const auto *list : {&table.publications, &table.subscriptions}) {
    for (const TopicEntry &e : *list) {
      ASSERT_NE(e.codec, nullptr) << e.wire_name;
      EXPECT_EQ(std::string(e.codec->wire().ros_type), e.wire->ros_type);
    }
  }
}

struct Bad {
  const char *what;
  const char *yaml;
  const char *message;
};

TEST(TopicTable, MistakesAreRefusedWithTheEntryNamed) {
  const Bad cases[] = {
      {"typo in a key", "publications:\n  - topic: vehicle_status\n    type: px4_msgs/msg/VehicleStatus\n    rate_limt: 5\n",
       "vehicle_status: unknown key 'rate_limt'"},
      {"no such topic", "publications:\n  - topic: vehicle_statuz\n    type: px4_msgs/msg/VehicleStatus\n",
       "no uORB topic 'vehicle_statuz'"},
      {"no such type", "publications:\n  - topic: vehicle_status\n    type: px4_msgs/msg/VehicleStatuz\n",
       "unknown type 'px4_msgs/msg/VehicleStatuz'"},
      {"unsound mapping", "publications:\n  - topic: vehicle_status\n    type: px4_msgs/msg/VehicleStatus\n",
       "failure_detector_status"},
      {"rate out of range",
       "publications:\n  - topic: vehicle_attitude\n    type: px4_msgs/msg/VehicleAttitude\n    rate_limit: -1\n",
       "rate_limit -1 out of"},
      {"bad qos", "publications:\n  - topic: vehicle_attitude\n    type: px4_msgs/msg/VehicleAttitude\n    qos: fast\n",
       "qos 'fast'"},
      {"command qos outbound",
       "publications:\n  - topic: vehicle_attitude\n    type: px4_msgs/msg/VehicleAttitude\n    qos: command\n",
       "qos command is for subscriptions"},
      {"twice",
       "publications:\n  - topic: vehicle_attitude\n    type: px4_msgs/msg/VehicleAttitude\n"
       "  - topic: vehicle_attitude\n    type: px4_msgs/msg/VehicleAttitude\n",
       "listed twice"},
      {"subscription without check",
       "subscriptions:\n  - topic: vehicle_command\n    type: px4_msgs/msg/VehicleCommand\n",
       "needs 'check'"},
      {"check on the wrong message",
       "subscriptions:\n  - topic: vehicle_command\n    type: px4_msgs/msg/VehicleCommand\n    check: trajectory_setpoint\n",
       "works on offboard_trajectory_setpoint, not on vehicle_command"},
      {"fill with a word",
       "publications:\n  - topic: vehicle_attitude\n    type: px4_msgs/msg/VehicleAttitude\n    fill: {quat_reset_counter: many}\n",
       "neither a number nor 'param NAME'"},
      {"unknown section", "publication:\n  - topic: vehicle_attitude\n", "unknown section 'publication'"},
      {"not yaml", "publications: [ {", "dds_topics.yaml"},
  };
  for (const Bad &b : cases) {
    auto t = parse_topic_table(b.yaml);
    ASSERT_FALSE(t.ok()) << b.what;
    EXPECT_NE(t.error().find(b.message), std::string::npos) << b.what << ": " << t.error();
  }
  EXPECT_FALSE(load_topic_table("/nonexistent/dds_topics.yaml").ok());
}

TEST(TopicTable, WireNamesAndNamespaces) {
  EXPECT_EQ(wire_topic("", true, "vehicle_status"), "rt/fmu/out/vehicle_status");
  EXPECT_EQ(wire_topic("uav_1", false, "vehicle_command"), "rt/uav_1/fmu/in/vehicle_command");
  EXPECT_EQ(normalize_namespace("/fleet/uav_2").value(), "fleet/uav_2");
  EXPECT_EQ(normalize_namespace("").value(), "");
  for (const char *bad : {"1uav", "uav 1", "uav-1", "uav//1", "uav/", "../x"}) {
    EXPECT_FALSE(normalize_namespace(bad).ok()) << bad;
  }
}

}  // namespace
}  // namespace omnindt::dds
