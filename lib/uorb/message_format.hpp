#pragma once
// Reads a message through its ULog field string: what `listener` prints, and what the logger
// and the ULog reader use to walk nested types. No generated per-message code is needed.

#include <cstddef>
#include <functional>
#include <iosfwd>
#include <string>
#include <string_view>
#include <vector>

#include "uorb/orb_metadata.hpp"
#include "util/Expected.hpp"

namespace uORB {

struct FieldDescription {
  std::string type;       // "float", "uint8_t", or a nested message name
  int array_size{0};      // 0: scalar
  std::string name;
  size_t offset{0};       // bytes from the start of the message
  size_t element_size{0}; // bytes of one element
};

// Size of a primitive ULog type, 0 if the name is not a primitive.
size_t primitive_size(std::string_view type);

// Splits "type[n] name;..." into fields with offsets. Nested sizes come from `nested_size`
// (returns 0 for an unknown type). Fails, with a reason, on a malformed string.
omnindt::Expected<std::vector<FieldDescription>> parse_fields(std::string_view fields,
                                                              const std::function<size_t(std::string_view)> &nested_size);

// Prints every field by name, nested messages indented, padding skipped.
void print_message(std::ostream &out, const orb_metadata *meta, const void *data);

}  // namespace uORB
