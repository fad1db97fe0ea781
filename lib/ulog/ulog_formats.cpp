#include "ulog/ulog_formats.hpp"

#include "ulog/ulog_reader.hpp"
#include "uorb/topics/uorb_topics.hpp"

namespace ulog {

namespace {

bool collect(const std::string &name, const FieldResolver &resolve, std::set<std::string> &seen,
             std::vector<FormatDefinition> &out, std::string &error, int depth) {
  if (seen.count(name)) return true;
  if (depth > 16) {
    error = "nested message cycle at " + name;
    return false;
  }
  const char *fields = resolve(name);
  if (fields == nullptr) {
    error = "unknown message '" + name + "'";
    return false;
  }
  std::vector<FormatField> parsed;
  if (!Reader::parse_fields(fields, parsed, error)) {
    error = name + ": " + error;
    return false;
  }
  for (const FormatField &f : parsed) {
    if (Reader::primitive_size(f.type) == 0 && !collect(f.type, resolve, seen, out, error, depth + 1)) return false;
  }
  seen.insert(name);
  out.push_back(FormatDefinition{name, fields});
  return true;
}

}  // namespace

bool collect_formats(const std::string &message_name, const FieldResolver &resolve, std::set<std::string> &seen,
                     std::vector<FormatDefinition> &out, std::string &error) {
  return collect(message_name, resolve, seen, out, error, 0);
}

bool collect_topic_formats(const orb_metadata *topic, const FieldResolver &resolve, std::set<std::string> &seen,
                           std::vector<FormatDefinition> &out, std::string &error) {
  if (seen.count(topic->o_name)) return true;
  std::vector<FormatField> parsed;
  if (!Reader::parse_fields(topic->o_fields, parsed, error)) {
    error = std::string(topic->o_name) + ": " + error;
    return false;
  }
  for (const FormatField &f : parsed) {
    if (Reader::primitive_size(f.type) == 0 && !collect(f.type, resolve, seen, out, error, 1)) return false;
  }
  seen.insert(topic->o_name);
  out.push_back(FormatDefinition{topic->o_name, topic->o_fields});
  return true;
}

FieldResolver bus_field_resolver() {
  return [](const std::string &name) -> const char * {
    const orb_metadata *m = uORB::message_by_name(name.c_str());
    return m ? m->o_fields : nullptr;
  };
}

}  // namespace ulog
