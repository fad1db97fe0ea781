#include "dds/TopicTable.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "uorb/topics/uorb_topics.hpp"

namespace omnindt::dds {

const char *to_string(QosClass c) {
  switch (c) {
    case QosClass::Telemetry: return "telemetry";
    case QosClass::State: return "state";
    case QosClass::Command: return "command";
  }
  return "?";
}

QosSpec default_qos(QosClass c) {
  switch (c) {
    case QosClass::Telemetry: return QosSpec{false, true, 1};
    case QosClass::State: return QosSpec{true, true, 1};
    case QosClass::Command: return QosSpec{true, false, 8};
  }
  return {};
}

std::string wire_topic(const std::string &ns, bool outbound, const std::string &name) {
  return "rt/" + (ns.empty() ? std::string() : ns + "/") + (outbound ? "fmu/out/" : "fmu/in/") + name;
}

Expected<std::string> normalize_namespace(const std::string &ns) {
  std::string n = ns;
  if (!n.empty() && n.front() == '/') n.erase(0, 1);
  static const std::regex rule("^[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*$");
  if (!n.empty() && !std::regex_match(n, rule)) {
    return Expected<std::string>::failure("namespace '" + ns +
                                          "' is not a ROS 2 name (letters, digits, '_', segments split by '/')");
  }
  return n;
}

namespace {

using Error = Expected<TopicTable>;

struct EntryParser {
  const std::string &origin;
  std::string where;
  std::string error;

  bool fail(const std::string &what) {
    error = origin + ": " + where + ": " + what;
    return false;
  }

  bool check_keys(const YAML::Node &n, std::initializer_list<const char *> allowed) {
    for (const auto &kv : n) {
      const std::string key = kv.first.as<std::string>();
      bool ok = false;
      for (const char *a : allowed) ok = ok || key == a;
      if (!ok) return fail("unknown key '" + key + "'");
    }
    return true;
  }

  bool number(const YAML::Node &n, const char *key, double lo, double hi, double &out) {
    if (!n[key]) return true;
    try {
      out = n[key].as<double>();
    } catch (const YAML::Exception &) {
      return fail(std::string(key) + " is not a number");
    }
    if (!std::isfinite(out) || out < lo || out > hi) {
      std::ostringstream s;
      s << key << " " << out << " out of " << lo << ".." << hi;
      return fail(s.str());
    }
    return true;
  }

  bool entry(const YAML::Node &n, bool outbound, TopicEntry &e) {
    if (!n.IsMap()) return fail("an entry must be a map");
    if (n["topic"]) where = n["topic"].as<std::string>();
    if (outbound) {
      if (!check_keys(n, {"topic", "type", "rate_limit", "qos", "depth", "instance", "name", "drop", "fill"})) return false;
    } else {
      if (!check_keys(n, {"topic", "uorb", "type", "rate_limit", "qos", "depth", "check", "drop", "fill"})) return false;
    }
    if (!n["topic"] || !n["type"]) return fail("needs 'topic' and 'type'");
    e.topic = n["topic"].as<std::string>();
    where = e.topic;
    e.wire_name = n["name"] ? n["name"].as<std::string>() : e.topic;
    const std::string uorb = (!outbound && n["uorb"]) ? n["uorb"].as<std::string>() : e.topic;
    if (!outbound) {
      e.wire_name = e.topic;
      e.topic = uorb;
    }
    if (!std::regex_match(e.wire_name, std::regex("^[a-z][a-z0-9_]*$"))) return fail("wire name '" + e.wire_name + "' must be snake_case");
    e.meta = uORB::topic_by_name(e.topic.c_str());
    if (e.meta == nullptr) return fail("no uORB topic '" + e.topic + "' in this image");
    const std::string type = n["type"].as<std::string>();
    e.wire = find_message(type);
    if (e.wire == nullptr) return fail("unknown type '" + type + "' (generated: msg/*.msg as omnindt_msgs, msg/px4_msgs)");
    double rate = 0, depth = -1, instance = 0;
    if (!number(n, "rate_limit", 0, 10000, rate) || !number(n, "depth", 1, 1000, depth) ||
        !number(n, "instance", 0, 9, instance)) {
      return false;
    }
    e.rate_limit_hz = rate;
    e.instance = static_cast<uint8_t>(instance);
    const std::string qos = n["qos"] ? n["qos"].as<std::string>() : (outbound ? "telemetry" : "command");
    if (qos == "telemetry") {
      e.qos_class = QosClass::Telemetry;
    } else if (qos == "state") {
      e.qos_class = QosClass::State;
    } else if (qos == "command") {
      e.qos_class = QosClass::Command;
    } else {
      return fail("qos '" + qos + "' is not telemetry, state or command");
    }
    if (outbound == (e.qos_class == QosClass::Command)) {
      return fail(outbound ? "qos command is for subscriptions" : "subscriptions use qos command");
    }
    e.qos = default_qos(e.qos_class);
    if (depth > 0) e.qos.depth = static_cast<uint16_t>(depth);
    if (!outbound) {
      if (!n["check"]) return fail("a subscription needs 'check' (the inbound rules it passes)");
      const auto c = parse_inbound_check(n["check"].as<std::string>());
      if (!c) return fail("unknown check '" + n["check"].as<std::string>() + "'");
      e.check = *c;
      if (std::strcmp(e.meta->o_message, uorb_message_of(e.check)) != 0) {
        return fail(std::string("check ") + to_string(e.check) + " works on " + uorb_message_of(e.check) +
                    ", not on " + e.meta->o_message);
      }
    }
    if (n["drop"]) {
      if (!n["drop"].IsSequence()) return fail("drop must be a list of field names");
      for (const auto &d : n["drop"]) e.mapping.drop.push_back(d.as<std::string>());
    }
    if (n["fill"]) {
      if (!n["fill"].IsMap()) return fail("fill must map field names to values");
      for (const auto &kv : n["fill"]) {
        const std::string field = kv.first.as<std::string>();
        const std::string value = kv.second.as<std::string>();
        if (value.rfind("param ", 0) == 0) {
          e.fill_params.emplace_back(field, value.substr(6));
          e.mapping.fill.emplace_back(field, 0.0);
        } else {
          double v = 0;
          try {
            v = kv.second.as<double>();
          } catch (const YAML::Exception &) {
            return fail("fill " + field + ": '" + value + "' is neither a number nor 'param NAME'");
          }
          e.mapping.fill.emplace_back(field, v);
        }
      }
    }
    const MessageDesc *ours = find_uorb_message(e.meta->o_message);
    if (ours == nullptr) return fail(std::string("no DDS type table entry for uORB message ") + e.meta->o_message);
    auto codec = CdrCodec::create(*ours, e.wire, e.mapping);
    if (!codec.ok()) return fail(codec.error());
    e.codec = std::make_shared<const CdrCodec>(std::move(codec.value()));
    return true;
  }
};

}  // namespace

Expected<TopicTable> parse_topic_table(const std::string &yaml_text, const std::string &origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception &e) {
    return Error::failure(origin + ": " + e.what());
  }
  if (!root.IsMap()) return Error::failure(origin + ": expected 'publications' and 'subscriptions' lists");
  TopicTable table;
  EntryParser p{origin, "", ""};
  for (const auto &kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (key != "publications" && key != "subscriptions") {
      return Error::failure(origin + ": unknown section '" + key + "'");
    }
  }
  std::set<std::string> names[2];
  try {
    for (int outbound = 1; outbound >= 0; --outbound) {
      const YAML::Node list = root[outbound ? "publications" : "subscriptions"];
      if (!list) continue;
      if (!list.IsSequence()) return Error::failure(origin + ": " + (outbound ? "publications" : "subscriptions") + " must be a list");
      for (const auto &n : list) {
        TopicEntry e;
        if (!p.entry(n, outbound != 0, e)) return Error::failure(p.error);
        if (!names[outbound].insert(e.wire_name).second) {
          return Error::failure(origin + ": " + e.wire_name + ": listed twice");
        }
        (outbound ? table.publications : table.subscriptions).push_back(std::move(e));
      }
    }
  } catch (const YAML::Exception &e) {
    return Error::failure(origin + ": " + p.where + ": " + e.what());
  }
  return table;
}

Expected<TopicTable> load_topic_table(const std::string &path) {
  std::ifstream in(path);
  if (!in) return Error::failure("cannot read the DDS topic table " + path);
  std::stringstream s;
  s << in.rdbuf();
  return parse_topic_table(s.str(), path);
}

}  // namespace omnindt::dds
