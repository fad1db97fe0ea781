#pragma once

#include <cstdint>

// What the bus knows of a topic. One constant object per topic, generated from msg/*.msg.
struct orb_metadata {
  const char *o_name;        // topic name, e.g. "vehicle_odometry"
  const char *o_message;     // message (struct / ULog format) name, e.g. "vehicle_odometry"
  const char *o_fields;      // ULog field description: "uint64_t timestamp;float[3] position;..."
  uint16_t o_size;           // sizeof the struct, a multiple of 8 bytes
  uint16_t o_size_no_padding;  // bytes without trailing padding
  uint8_t o_id;              // index into uORB::topics(), == static_cast<uint8_t>(ORB_ID::name)
  uint8_t o_queue;           // queue length, a power of two
};

#define ORB_DECLARE(name) extern const struct orb_metadata orb_topic_##name
#define ORB_ID(name) (&orb_topic_##name)
