#pragma once
// Plain CDR (XCDR1, what ROS 2 Humble and Jazzy put on the wire) between a uORB struct and a wire
// type, without Fast DDS: the bridge's serialiser, proven byte-identical to fastddsgen's output by
// lib/dds/FastddsgenGolden_test.cpp for every generated type, in both directions.
//
// A codec is compiled once from two descriptors: the uORB message (our layout: fields ordered by
// alignment, at generated offsets) and the wire type (declaration order). Wire fields are taken
// from the uORB field of the same name; a wire field the uORB message lacks (or that is dropped)
// gets its fill value (0 unless configured). Same-named fields must agree in kind and array
// length, else create() refuses with the field named. All generated types are fixed-size, so
// every field sits at a fixed CDR offset and (de)serialising is a list of copies.
//
// Encoding: 4-byte encapsulation header (CDR_LE 00 01 00 00, or CDR_BE 00 00 00 00 when decoding),
// then the fields, each aligned to its element size (8 for 64-bit: XCDR1) relative to the end of
// the header. Bools are written as 0/1 whatever the struct byte holds; a received bool other than
// 0/1 is an error (fastcdr refuses it too). Decoding never reads past `len`.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "util/Expected.hpp"
#include "dds/TypeDescriptor.hpp"

namespace omnindt::dds {

struct MappingOptions {
  std::vector<std::string> drop;                      // wire fields not taken from the uORB message
  std::vector<std::pair<std::string, double>> fill;   // wire field -> value when not taken (default 0)
};

enum class DecodeError : uint8_t { None, Short, Encapsulation, Bool };
const char *to_string(DecodeError e);

inline constexpr uint32_t kEncapsulationSize = 4;

class CdrCodec {
 public:
  // Wire type == the uORB message's own omnindt_msgs type when `wire` is nullptr.
  static Expected<CdrCodec> create(const MessageDesc &uorb, const MessageDesc *wire = nullptr,
                                   const MappingOptions &options = {});

  const MessageDesc &uorb() const { return *uorb_; }
  const MessageDesc &wire() const { return *wire_; }
  // Encapsulation + body (the same for every sample: fixed-size types).
  uint32_t serialized_size() const { return kEncapsulationSize + body_size_; }
  // Largest CDR body any sample of the wire type may take, as fastddsgen computes it.
  uint32_t max_body_size() const { return body_size_; }

  // Writes the sample; returns the bytes written (serialized_size()), 0 if `capacity` is short.
  uint32_t serialize(const void *uorb_struct, uint8_t *out, uint32_t capacity) const;
  // Fills the uORB struct (zeroed first, so unmapped fields are 0) from a received sample.
  DecodeError deserialize(const uint8_t *in, uint32_t len, void *uorb_struct) const;

  // Human-readable mapping: our fields that stay on the vehicle, wire fields we fill.
  const std::vector<std::string> &unsent_fields() const { return unsent_; }
  const std::vector<std::string> &filled_fields() const { return filled_; }

 private:
  struct Op {
    uint32_t wire_offset;  // from the end of the encapsulation header
    int32_t uorb_offset;   // kNoOffset: fill
    uint16_t count;        // elements
    uint8_t elem_size;
    FieldKind kind;
    double fill;
  };
  CdrCodec() = default;

  const MessageDesc *uorb_{nullptr};
  const MessageDesc *wire_{nullptr};
  uint32_t body_size_{0};
  std::vector<Op> ops_;
  std::vector<std::string> unsent_;
  std::vector<std::string> filled_;

  friend class CodecBuilder;
};

// CDR body size of a wire type (fastddsgen's getMaxCdrSerializedSize at alignment 0).
uint32_t cdr_body_size(const MessageDesc &wire);

}  // namespace omnindt::dds
