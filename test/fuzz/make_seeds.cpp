// Writes the seeds no text editor makes: a small ULog by the project's writer (formats with a
// nested type and arrays, infos, a multi info, parameters and defaults, two subscriptions with
// data, logged and tagged text, a sync marker) and one plausible DDS sample per inbound topic,
// serialized by the bridge's own codecs, in the input layout of dds_inbound_fuzz. The fuzz build
// runs it into <build>/fuzz-seeds (target fuzz_seeds; README "Fuzzing"): a ULog is build output, not
// a file to commit.
//   make_seeds <corpus dir>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "dds/TopicTable.hpp"
#include "uorb/orb_metadata.hpp"
#include "uorb/topics/offboard_control_mode.hpp"
#include "uorb/topics/offboard_trajectory_setpoint.hpp"
#include "uorb/topics/timesync.hpp"
#include "uorb/topics/vehicle_command.hpp"
#include "uorb/topics/vehicle_odometry.hpp"
#include "ulog/ulog_writer.hpp"

namespace {

void write(const std::filesystem::path &path, const std::vector<uint8_t> &bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char *>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  std::printf("%s: %zu bytes\n", path.c_str(), bytes.size());
}

int ulog_seed(const std::filesystem::path &dir) {
  const std::string path = (dir / "small_by_writer.ulg").string();
  ulog::LogWriter writer;
  if (!writer.start_file(path, 1234567)) return 1;
  writer.write_flag_bits(0, 0);
  writer.write_info_string("sys_name", "omnindt");
  writer.write_info_int32("ver_hw_rev", 3);
  writer.write_info_multi("perf_top", "estimator 12%", false);
  writer.write_info_multi("perf_top", " logger 2%", true);
  writer.write_format("vec3", "float x;float y;float z;");
  writer.write_format("pose", "uint64_t timestamp;vec3 position;float[4] q;uint8_t frame;uint8_t[7] _padding0;");
  writer.write_format("status", "uint64_t timestamp;int32_t mode;bool armed;char[3] tag;");
  writer.write_parameter_int32("SYS_AUTOSTART", 4100);
  writer.write_parameter_float("VEH_MASS", 6.4f);
  writer.write_parameter_default_float("VEH_MASS", 6.4f, 1);
  writer.write_add_logged(0, 0, "pose");
  writer.write_add_logged(1, 1, "status");
  for (uint64_t k = 0; k < 3; ++k) {
    struct {
      uint64_t timestamp;
      float position[3];
      float q[4];
      uint8_t frame;
      uint8_t pad[7];
    } pose{1000 + k * 10000, {0.1f * static_cast<float>(k), 0, -1.5f}, {1, 0, 0, 0}, 1, {}};
    writer.write_data(0, &pose, sizeof pose);
    struct {
      uint64_t timestamp;
      int32_t mode;
      bool armed;
      char tag[3];
    } __attribute__((packed)) status{1000 + k * 10000, 2, k > 0, {'a', 'b', 'c'}};
    writer.write_data(1, &status, sizeof status);
  }
  writer.write_logging(ulog::LogLevel::Info, 21000, "takeoff");
  writer.write_logging_tagged(ulog::LogLevel::Warning, 7, 22000, "gauge silent");
  writer.write_parameter_float("VEH_MASS", 6.5f);
  writer.write_sync();
  writer.stop();
  std::ifstream in(path, std::ios::binary);
  std::printf("%s: %zu bytes\n", path.c_str(), static_cast<size_t>(std::filesystem::file_size(path)));
  return 0;
}

int dds_seeds(const std::filesystem::path &dir) {
  auto table = omnindt::dds::load_topic_table(OMNINDT_DDS_TOPICS_FILE);
  if (!table) {
    std::fprintf(stderr, "%s\n", table.error().c_str());
    return 1;
  }
  const uint64_t now_us = 50'000'000;  // the vehicle clock when the sample arrives
  for (size_t i = 0; i < table.value().subscriptions.size(); ++i) {
    const omnindt::dds::TopicEntry &e = table.value().subscriptions[i];
    std::vector<uint64_t> sample(e.meta->o_size / 8 + 1, 0);
    const std::string m = e.meta->o_message;
    if (m == "vehicle_odometry") {
      auto &o = *reinterpret_cast<vehicle_odometry_s *>(sample.data());
      o.timestamp = o.timestamp_sample = now_us - 20000;
      o.q[0] = 1;
      o.position[2] = -1.5f;
      o.pose_frame = o.velocity_frame = 1;
      o.quality = 80;
    } else if (m == "offboard_trajectory_setpoint") {
      auto &s = *reinterpret_cast<offboard_trajectory_setpoint_s *>(sample.data());
      s.timestamp = now_us - 1000;
      s.position[0] = 1;
      s.position[2] = -1.5f;
      s.velocity[0] = s.velocity[1] = s.velocity[2] = NAN;
      s.acceleration[0] = s.acceleration[1] = s.acceleration[2] = NAN;
      s.jerk[0] = s.jerk[1] = s.jerk[2] = NAN;
      s.yaw = 0.5f;
      s.yawspeed = NAN;
    } else if (m == "offboard_control_mode") {
      auto &c = *reinterpret_cast<offboard_control_mode_s *>(sample.data());
      c.timestamp = now_us - 1000;
      c.position = true;
    } else if (m == "vehicle_command") {
      auto &c = *reinterpret_cast<vehicle_command_s *>(sample.data());
      c.timestamp = now_us - 1000;
      c.command = vehicle_command_s::VEHICLE_CMD_COMPONENT_ARM_DISARM;
      c.param1 = 1;
      c.target_system = 1;
      c.source_system = 255;
    } else if (m == "timesync") {
      auto &t = *reinterpret_cast<timesync_s *>(sample.data());
      t.timestamp = t.client_send = 123456789;
      t.client_id = 42;
      t.seq = 1;
    }
    std::vector<uint8_t> bytes(17 + e.codec->serialized_size());
    bytes[0] = static_cast<uint8_t>(i);
    const uint64_t arrival = now_us << 8 | 1;  // bit 0 of byte 1: time sync converged
    const int64_t offset = 0;
    std::memcpy(bytes.data() + 1, &arrival, 8);
    std::memcpy(bytes.data() + 9, &offset, 8);
    if (e.codec->serialize(sample.data(), bytes.data() + 17, e.codec->serialized_size()) == 0) return 1;
    write(dir / (e.topic + ".sample"), bytes);
  }
  return 0;
}

}  // namespace

int main(int argc, char **argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_seeds <corpus dir>\n");
    return 2;
  }
  const std::filesystem::path corpus = argv[1];
  std::filesystem::create_directories(corpus / "ulog_reader");
  std::filesystem::create_directories(corpus / "dds_inbound");
  return ulog_seed(corpus / "ulog_reader") | dds_seeds(corpus / "dds_inbound");
}
