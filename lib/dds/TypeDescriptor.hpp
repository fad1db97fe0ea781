#pragma once
// What the DDS side knows of a message type: its fields in declaration order (the order CDR
// serialises, not the uORB struct's alignment order), the ROS 2 names and the RIHS01 type hash.
// The table is generated from msg/*.msg (package omnindt_msgs, with the uORB struct offsets) and
// msg/px4_msgs/*.msg (package px4_msgs, wire layouts only) by Tools/msg/generate_msgs.py.
// No Fast DDS include here: the codec, the tests and the companion tools use it as plain data.

#include <cstdint>
#include <span>
#include <string_view>

namespace omnindt::dds {

enum class FieldKind : uint8_t { Bool, Char, Byte, Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64, Nested };

// Bytes of one element of a primitive kind (0 for Nested).
constexpr uint32_t kind_size(FieldKind k) {
  switch (k) {
    case FieldKind::Bool:
    case FieldKind::Char:
    case FieldKind::Byte:
    case FieldKind::Int8:
    case FieldKind::UInt8: return 1;
    case FieldKind::Int16:
    case FieldKind::UInt16: return 2;
    case FieldKind::Int32:
    case FieldKind::UInt32:
    case FieldKind::Float32: return 4;
    case FieldKind::Int64:
    case FieldKind::UInt64:
    case FieldKind::Float64: return 8;
    case FieldKind::Nested: return 0;
  }
  return 0;
}
const char *kind_name(FieldKind k);

inline constexpr int32_t kNoOffset = -1;

struct MessageDesc;

struct FieldDesc {
  const char *name;
  FieldKind kind;
  uint16_t array_len;   // 0: scalar
  int32_t uorb_offset;  // byte offset in the uORB struct; kNoOffset for wire-only types
  const MessageDesc *nested;
};

struct MessageDesc {
  const char *package;    // "omnindt_msgs" or "px4_msgs"
  const char *name;       // "VehicleOdometry"
  const char *ros_type;   // "px4_msgs/msg/VehicleOdometry"
  const char *dds_type;   // "px4_msgs::msg::dds_::VehicleOdometry_" (what -typeros2 registers)
  const char *type_hash;  // "RIHS01_<64 hex>"
  const FieldDesc *fields;
  uint16_t field_count;
  uint16_t uorb_size;         // sizeof the uORB struct; 0 for wire-only types
  const char *uorb_message;   // uORB message (orb_metadata::o_message), nullptr for wire-only types

  std::span<const FieldDesc> field_span() const { return {fields, field_count}; }
  bool has_uorb_layout() const { return uorb_size != 0; }
};

// Every generated type (omnindt_msgs first, then px4_msgs).
std::span<const MessageDesc *const> all_messages();
// By ROS type name ("px4_msgs/msg/VehicleStatus") or DDS name; nullptr if unknown.
const MessageDesc *find_message(std::string_view ros_or_dds_type);
// The omnindt_msgs type of a uORB message name ("vehicle_odometry"); nullptr if unknown.
const MessageDesc *find_uorb_message(std::string_view uorb_message);

}  // namespace omnindt::dds
