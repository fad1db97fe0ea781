#include "ulog/ulog_formats.hpp"

#include "ulog/ulog_reader.hpp"
#include "uorb/topics/uorb_topics.hpp"

namespace ulog {

namespace {

using omnindt::Status;

// The definitions of the nested (non-primitive) types among `fields`, each once.
Status collect(const std::string &name, const FieldResolver &resolve, std::set<std::string> &seen,
               std::vector<FormatDefinition> &out, int depth);

Status collect_nested(const std::vector<FormatField> &fields, const FieldResolver &resolve,
                      std::set<std::string> &seen, std::vector<FormatDefinition> &out, int depth) {
  for (const FormatField &f : fields) {
    if (Reader::primitive_size(f.type) != 0) continue;
    if (Status nested = collect(f.type, resolve, seen, out, depth); !nested) return nested;
  }
  return Status::success();
}

Status collect(const std::string &name, const FieldResolver &resolve, std::set<std::string> &seen,
               std::vector<FormatDefinition> &out, int depth) {
  if (seen.count(name)) return Status::success();
  if (depth > 16) {
    return Status::failure("nested message cycle at " + name);
  }
  const char *fields = resolve(name);
  if (fields == nullptr) {
    return Status::failure("unknown message '" + name + "'");
  }
  const omnindt::Expected<std::vector<FormatField>> parsed = Reader::parse_fields(fields);
  if (!parsed) {
    return Status::failure(name + ": " + parsed.error());
  }
  if (Status nested = collect_nested(parsed.value(), resolve, seen, out, depth + 1); !nested) return nested;
  seen.insert(name);
  out.push_back(FormatDefinition{name, fields});
  return Status::success();
}

}  // namespace

Status collect_formats(const std::string &message_name, const FieldResolver &resolve, std::set<std::string> &seen,
                       std::vector<FormatDefinition> &out) {
  return collect(message_name, resolve, seen, out, 0);
}

Status collect_topic_formats(const orb_metadata *topic, const FieldResolver &resolve, std::set<std::string> &seen,
                             std::vector<FormatDefinition> &out) {
  if (seen.count(topic->o_name)) return Status::success();
  const omnindt::Expected<std::vector<FormatField>> parsed = Reader::parse_fields(topic->o_fields);
  if (!parsed) {
    return Status::failure(std::string(topic->o_name) + ": " + parsed.error());
  }
  if (Status nested = collect_nested(parsed.value(), resolve, seen, out, 1); !nested) return nested;
  seen.insert(topic->o_name);
  out.push_back(FormatDefinition{topic->o_name, topic->o_fields});
  return Status::success();
}

FieldResolver bus_field_resolver() {
  return [](const std::string &name) -> const char * {
    const orb_metadata *m = uORB::message_by_name(name.c_str());
    return m ? m->o_fields : nullptr;
  };
}

}  // namespace ulog
