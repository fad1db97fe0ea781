#pragma once
// Builds the 'F' definitions a set of messages needs: each message's field string plus, found
// recursively, every nested message type it uses, each exactly once, nested ones first.
// Limits: nested type names must be resolvable (unknown names are reported, not guessed).

#include <functional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "uorb/orb_metadata.hpp"
#include "util/Expected.hpp"

namespace ulog {

struct FormatDefinition {
  std::string name;    // message (format) name
  std::string fields;  // "uint64_t timestamp;float[3] xyz;..."
};

// Returns the field string of a message name, or nullptr if unknown.
using FieldResolver = std::function<const char *(const std::string &message_name)>;

// Appends the definitions of `message_name` and its nested types that are not yet in `seen`.
// Fails (with a reason) if a field string is malformed or a nested type cannot be resolved.
omnindt::Status collect_formats(const std::string &message_name, const FieldResolver &resolve,
                                std::set<std::string> &seen, std::vector<FormatDefinition> &out);

// The definitions one logged topic needs: its nested types (by message name), then a format
// named after the topic itself (as PX4 does), so that topics sharing a message type (# TOPICS,
// e.g. vehicle_local_position and vehicle_local_position_groundtruth) stay apart in the log.
omnindt::Status collect_topic_formats(const orb_metadata *topic, const FieldResolver &resolve,
                                      std::set<std::string> &seen, std::vector<FormatDefinition> &out);

// The resolver over the generated topic table (uORB::message_by_name).
FieldResolver bus_field_resolver();

}  // namespace ulog
