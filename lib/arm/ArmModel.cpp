#include "arm/ArmModel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <vector>

#include <Eigen/Eigenvalues>

#include <sys/stat.h>

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

namespace omnindt::arm {

namespace {

Pose toPose(const urdf::Pose &p) {
  Pose t = Pose::Identity();
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return t;
}

// Mass properties of a URDF inertial element, in its link's frame.
MassProperties toMassProperties(const urdf::Inertial &in) {
  const Pose origin = toPose(in.origin);
  Eigen::Matrix3d local;
  local << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  MassProperties m;
  m.mass = in.mass;
  m.com = origin.translation();
  m.inertia = origin.linear() * local * origin.linear().transpose();
  return m;
}

MassProperties transformed(const MassProperties &m, const Pose &t) {
  MassProperties out = m;
  out.com = t * m.com;
  out.inertia = t.linear() * m.inertia * t.linear().transpose();
  return out;
}

Eigen::Matrix3d parallelAxis(double mass, const Eigen::Vector3d &d) {
  return mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
}

// Two bodies rigidly joined, in a common frame.
MassProperties combined(const MassProperties &a, const MassProperties &b) {
  MassProperties out;
  out.mass = a.mass + b.mass;
  if (out.mass <= 0.0) {
    return out;
  }
  out.com = (a.mass * a.com + b.mass * b.com) / out.mass;
  out.inertia = a.inertia + parallelAxis(a.mass, a.com - out.com) + b.inertia +
                parallelAxis(b.mass, b.com - out.com);
  return out;
}

// Bounds on untrusted input, checked before the parser sees it. The XML parser recurses once
// per nesting level: without a bound, a file of nested elements overflows the stack.
constexpr size_t kMaxUrdfBytes = 4 * 1024 * 1024;
constexpr int kMaxXmlDepth = 64;
// Plausible mass properties of one link of an arm a drone carries.
constexpr double kMaxLinkMassKg = 100.0;
constexpr double kMaxPrincipalMomentKgM2 = 1000.0;
constexpr double kTriangleSlack = 0.01;

// The offset of the first byte that is not part of a well-formed UTF-8 sequence (RFC 3629: no
// overlong forms, no surrogates, nothing above U+10FFFF), or npos. XML text is UTF-8; the XML
// parser urdfdom uses (TinyXML 2.6) takes a lead byte's length on trust and reads past the end of
// the text when a file ends inside a sequence (an ASan heap overflow found by the urdf fuzzer).
size_t firstInvalidUtf8(std::string_view text) {
  size_t i = 0;
  while (i < text.size()) {
    const auto lead = static_cast<unsigned char>(text[i]);
    if (lead < 0x80) {
      ++i;
      continue;
    }
    size_t length = 0;
    unsigned char min_second = 0x80;
    unsigned char max_second = 0xBF;
    if (lead >= 0xC2 && lead <= 0xDF) {
      length = 2;
    } else if (lead >= 0xE0 && lead <= 0xEF) {
      length = 3;
      if (lead == 0xE0) min_second = 0xA0;  // overlong
      if (lead == 0xED) max_second = 0x9F;  // UTF-16 surrogates
    } else if (lead >= 0xF0 && lead <= 0xF4) {
      length = 4;
      if (lead == 0xF0) min_second = 0x90;  // overlong
      if (lead == 0xF4) max_second = 0x8F;  // above U+10FFFF
    } else {
      return i;  // a continuation byte without a lead, C0/C1 (overlong) or F5..FF
    }
    if (i + length > text.size()) return i;
    const auto second = static_cast<unsigned char>(text[i + 1]);
    if (second < min_second || second > max_second) return i;
    for (size_t k = 2; k < length; ++k) {
      if ((static_cast<unsigned char>(text[i + k]) & 0xC0) != 0x80) return i;
    }
    i += length;
  }
  return std::string_view::npos;
}

// Size, encoding and element nesting depth by a linear scan that skips comments, CDATA, processing
// instructions, declarations and quoted attribute values. Text it cannot read as XML is left
// for the parser to refuse.
Status checkXmlBounds(std::string_view xml) {
  if (xml.size() > kMaxUrdfBytes) {
    return Status::failure("URDF of " + std::to_string(xml.size() / (1024 * 1024)) + " MiB is larger than the " +
                           std::to_string(kMaxUrdfBytes / (1024 * 1024)) + " MiB allowed");
  }
  if (const size_t bad = firstInvalidUtf8(xml); bad != std::string_view::npos) {
    const auto line = 1 + std::count(xml.begin(), xml.begin() + static_cast<std::ptrdiff_t>(bad), '\n');
    return Status::failure("URDF is not valid UTF-8: byte " + std::to_string(bad) + " (line " + std::to_string(line) +
                           ") does not start a well-formed character");
  }
  auto skipPast = [&](size_t from, std::string_view end) {
    const size_t at = xml.find(end, from);
    return at == std::string_view::npos ? xml.size() : at + end.size();
  };
  int depth = 0;
  size_t i = 0;
  while ((i = xml.find('<', i)) != std::string_view::npos) {
    const std::string_view rest = xml.substr(i);
    if (rest.starts_with("<!--")) {
      i = skipPast(i + 4, "-->");
    } else if (rest.starts_with("<![CDATA[")) {
      i = skipPast(i + 9, "]]>");
    } else if (rest.starts_with("<?")) {
      i = skipPast(i + 2, "?>");
    } else if (rest.starts_with("<!")) {
      i = skipPast(i + 2, ">");
    } else if (rest.starts_with("</")) {
      --depth;
      i = skipPast(i + 2, ">");
    } else {
      // A start tag: find its end outside quoted attribute values; "/>" closes it at once.
      char quote = 0;
      size_t j = i + 1;
      for (; j < xml.size(); ++j) {
        const char c = xml[j];
        if (quote != 0) {
          if (c == quote) quote = 0;
        } else if (c == '"' || c == '\'') {
          quote = c;
        } else if (c == '>') {
          break;
        }
      }
      if (j >= xml.size()) break;
      if (xml[j - 1] != '/' && ++depth > kMaxXmlDepth) {
        return Status::failure("URDF elements nested deeper than " + std::to_string(kMaxXmlDepth) + " levels");
      }
      i = j + 1;
    }
  }
  return Status::success();
}

// urdfdom puts each joint's child into its parent's list of children (shared_ptr) without looking
// for loops: a joint whose child is its own parent, or joints that close a cycle, leave a
// reference cycle that is never freed, whether its parse then fails or succeeds (found by the urdf
// fuzzer). The joints are read here first with the XML parser urdfdom itself uses, as urdfdom
// reads them, and a loop is refused before urdfdom builds its tree. Iterative (Kahn's
// topological sort): a long chain cannot exhaust the stack.
Status checkJointsFormNoLoop(const std::string &xml) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  const TiXmlElement *robot = doc.Error() ? nullptr : doc.FirstChildElement("robot");
  if (robot == nullptr) return Status::success();  // urdfdom refuses it in its own words
  std::map<std::string, std::vector<std::string>> children;
  std::map<std::string, size_t> parents;  // every link named by a joint -> joints naming it as child
  for (const TiXmlElement *j = robot->FirstChildElement("joint"); j != nullptr; j = j->NextSiblingElement("joint")) {
    const TiXmlElement *parent = j->FirstChildElement("parent");
    const TiXmlElement *child = j->FirstChildElement("child");
    const char *parent_link = parent != nullptr ? parent->Attribute("link") : nullptr;
    const char *child_link = child != nullptr ? child->Attribute("link") : nullptr;
    if (parent_link == nullptr || child_link == nullptr) continue;  // urdfdom refuses the joint
    const char *name = j->Attribute("name");
    if (std::string_view(parent_link) == child_link) {
      return Status::failure("joint '" + std::string(name != nullptr ? name : "") + "' makes link '" + child_link +
                             "' its own parent");
    }
    children[parent_link].push_back(child_link);
    parents.try_emplace(parent_link, 0);
    ++parents[child_link];
  }
  std::vector<std::string> roots;
  for (const auto &[link, count] : parents) {
    if (count == 0) roots.push_back(link);
  }
  size_t reached = 0;
  while (!roots.empty()) {
    const std::string link = std::move(roots.back());
    roots.pop_back();
    ++reached;
    for (const std::string &child : children[link]) {
      if (--parents[child] == 0) roots.push_back(child);
    }
  }
  if (reached == parents.size()) return Status::success();
  for (const auto &[link, count] : parents) {
    if (count > 0) return Status::failure("URDF joints form a loop (through or below link '" + link + "')");
  }
  return Status::success();
}

bool finite(const urdf::Pose &p) {
  return std::isfinite(p.position.x) && std::isfinite(p.position.y) && std::isfinite(p.position.z) &&
         std::isfinite(p.rotation.x) && std::isfinite(p.rotation.y) && std::isfinite(p.rotation.z) &&
         std::isfinite(p.rotation.w);
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

// A link's <inertial> must describe a physical body: finite, 0 < mass < kMaxLinkMassKg, an
// inertia tensor that is positive definite, not implausibly large, and whose principal moments
// satisfy the triangle inequality (I1 + I2 >= I3; every rigid body does).
Status checkInertial(const urdf::Link &link) {
  const urdf::Inertial &in = *link.inertial;
  const std::string where = "link '" + link.name + "': ";
  if (!finite(in.origin)) return Status::failure(where + "inertial origin is not finite");
  if (!std::isfinite(in.mass) || !(in.mass > 0.0) || !(in.mass < kMaxLinkMassKg)) {
    return Status::failure(where + "mass " + number(in.mass) + " kg is not in (0, " + number(kMaxLinkMassKg) + ") kg");
  }
  Eigen::Matrix3d inertia;
  inertia << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!inertia.allFinite()) return Status::failure(where + "inertia is not finite");
  const Eigen::Vector3d moments = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(inertia, Eigen::EigenvaluesOnly).eigenvalues();
  const std::string listed = " (principal moments " + number(moments[0]) + ", " + number(moments[1]) + ", " +
                             number(moments[2]) + " kg m^2)";
  if (!(moments[0] > 0.0)) return Status::failure(where + "inertia is not positive definite" + listed);
  if (moments[2] > kMaxPrincipalMomentKgM2) {
    return Status::failure(where + "inertia is implausibly large" + listed);
  }
  // Ascending order: only the largest can exceed the sum of the others. 1 % of slack for
  // hand-rounded values (a thin rod sits on the boundary, I1 ~ 0 and I2 = I3).
  if (moments[0] + moments[1] < moments[2] * (1.0 - kTriangleSlack)) {
    return Status::failure(where + "inertia violates the triangle inequality I1 + I2 >= I3" + listed);
  }
  return Status::success();
}

// urdfdom reports what it cannot read (an unparsable <inertial>, origin, limit) through
// console_bridge and then keeps the element half-read (a mass of 0, a default origin): its
// errors are collected here and make the load fail with the parser's own words.
class ParserErrors final : public console_bridge::OutputHandler {
 public:
  void log(const std::string &text, console_bridge::LogLevel level, const char *, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && messages_.size() < kMaxKept) messages_.push_back(text);
  }
  bool empty() const { return messages_.empty(); }
  std::string joined() const {
    std::string all;
    for (const std::string &m : messages_) all += (all.empty() ? "" : "; ") + m;
    return all;
  }

 private:
  static constexpr size_t kMaxKept = 8;
  std::vector<std::string> messages_;
};

// Parses with the parser's messages captured instead of printed. console_bridge has one global
// handler: parses are serialised so that each sees only its own messages.
urdf::ModelInterfaceSharedPtr parseCapturingErrors(const std::string &xml, ParserErrors &errors) {
  static std::mutex parse_mutex;
  std::lock_guard lock(parse_mutex);
  console_bridge::OutputHandler *previous = console_bridge::getOutputHandler();
  console_bridge::useOutputHandler(&errors);
  struct Restore {
    console_bridge::OutputHandler *handler;
    ~Restore() { console_bridge::useOutputHandler(handler); }
  } restore{previous};
  return urdf::parseURDF(xml);
}

std::string joinChildNames(const urdf::Link &link) {
  std::string names;
  for (const auto &child : link.child_links) {
    names += (names.empty() ? "" : ", ") + child->name;
  }
  return names;
}

}  // namespace

struct ArmModel::Pass {
  std::array<Pose, kJoints> frames;
  std::array<Eigen::Vector3d, kJoints> axes;  // joint axes in base
  Pose ft;
  Pose tool;
};

Expected<ArmModel> ArmModel::fromFile(const std::string &path, const FrameNames &names) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    return Expected<ArmModel>::failure("cannot open URDF file '" + path + "'");
  }
  if (!S_ISREG(st.st_mode)) {
    return Expected<ArmModel>::failure("URDF '" + path + "' is not a regular file");
  }
  if (static_cast<uint64_t>(st.st_size) > kMaxUrdfBytes) {
    return Expected<ArmModel>::failure(path + ": URDF of " + std::to_string(st.st_size / (1024 * 1024)) +
                                       " MiB is larger than the " + std::to_string(kMaxUrdfBytes / (1024 * 1024)) +
                                       " MiB allowed");
  }
  std::ifstream file(path);
  if (!file) {
    return Expected<ArmModel>::failure("cannot open URDF file '" + path + "'");
  }
  std::stringstream text;
  text << file.rdbuf();
  auto model = fromString(text.str(), names);
  if (!model) {
    return Expected<ArmModel>::failure(path + ": " + model.error());
  }
  return model;
}

Expected<ArmModel> ArmModel::fromString(const std::string &urdf_xml, const FrameNames &names) {
  using Result = Expected<ArmModel>;
  if (const Status bounded = checkXmlBounds(urdf_xml); !bounded.ok()) {
    return Result::failure(bounded.error());
  }
  if (const Status tree = checkJointsFormNoLoop(urdf_xml); !tree.ok()) {
    return Result::failure(tree.error());
  }
  urdf::ModelInterfaceSharedPtr urdf_model;
  ParserErrors parser_errors;
  try {
    urdf_model = parseCapturingErrors(urdf_xml, parser_errors);
  } catch (const std::exception &e) {  // urdfdom throws on some malformed numbers
    return Result::failure(std::string("URDF could not be parsed: ") + e.what());
  }
  if (!urdf_model) {
    return Result::failure("URDF could not be parsed (malformed XML or invalid robot description)" +
                           (parser_errors.empty() ? std::string() : ": " + parser_errors.joined()));
  }
  if (!parser_errors.empty()) {
    return Result::failure("URDF could not be parsed as written: " + parser_errors.joined());
  }
  // Every link with mass, used or not: a description with an impossible body is wrong as a whole.
  for (const auto &[name, link] : urdf_model->links_) {
    if (link && link->inertial) {
      if (const Status plausible = checkInertial(*link); !plausible.ok()) {
        return Result::failure(plausible.error());
      }
    }
  }
  const auto base = urdf_model->getLink(names.base);
  const auto tool = urdf_model->getLink(names.tool);
  const auto ft = urdf_model->getLink(names.ft_sensor);
  if (!base) {
    return Result::failure("base frame '" + names.base + "' is not a link of the URDF");
  }
  if (!tool) {
    return Result::failure("tool frame '" + names.tool + "' is not a link of the URDF");
  }
  if (!ft) {
    return Result::failure("F/T frame '" + names.ft_sensor + "' is not a link of the URDF");
  }

  // Path from base (exclusive) to tool (inclusive).
  std::vector<urdf::LinkConstSharedPtr> path;
  for (urdf::LinkConstSharedPtr link = tool; link != base; link = link->getParent()) {
    if (!link->getParent()) {
      return Result::failure("tool frame '" + names.tool + "' is not below base frame '" + names.base + "'");
    }
    path.push_back(link);
  }
  std::reverse(path.begin(), path.end());

  // Serial: every link from the base to the tool has exactly the next path link as its child.
  for (size_t i = 0; i <= path.size(); ++i) {
    const urdf::Link &link = (i == 0) ? *base : *path[i - 1];
    const size_t expected = (i < path.size()) ? 1 : 0;
    if (link.child_links.size() != expected) {
      return Result::failure("non-serial chain: link '" + link.name + "' has " +
                             std::to_string(link.child_links.size()) + " child links (" +
                             joinChildNames(link) + "), expected " + std::to_string(expected));
    }
  }

  ArmModel m;
  m.names_ = names;
  int segment = -1;                   // -1: still rigidly attached to the base
  Pose accumulated = Pose::Identity();  // current link frame in the current segment's frame
  int ft_index = -1;
  int last_moving_index = -1;
  std::vector<std::pair<Pose, MassProperties>> after_last_joint;  // (frame in last joint frame, body)
  for (size_t i = 0; i < path.size(); ++i) {
    const urdf::Link &link = *path[i];
    const urdf::Joint &joint = *link.parent_joint;
    if (!finite(joint.parent_to_joint_origin_transform)) {
      return Result::failure("joint '" + joint.name + "' (link '" + link.name + "'): origin is not finite");
    }
    const Pose origin = toPose(joint.parent_to_joint_origin_transform);
    if (joint.type == urdf::Joint::REVOLUTE) {
      ++segment;
      if (segment >= kJoints) {
        continue;  // counted below, reported as a wrong joint count
      }
      const auto s = static_cast<size_t>(segment);
      m.parent_to_joint_[s] = accumulated * origin;
      Eigen::Vector3d axis(joint.axis.x, joint.axis.y, joint.axis.z);
      if (!axis.allFinite() || axis.norm() < 1e-9) {
        return Result::failure("joint '" + joint.name + "' has a zero or non-finite axis");
      }
      m.axis_[s] = axis.normalized();
      m.joint_names_[s] = joint.name;
      if (!joint.limits || !(joint.limits->lower < joint.limits->upper) ||
          !(joint.limits->velocity > 0.0) || !(joint.limits->effort > 0.0) || !std::isfinite(joint.limits->lower) ||
          !std::isfinite(joint.limits->upper) || !std::isfinite(joint.limits->velocity) ||
          !std::isfinite(joint.limits->effort)) {
        return Result::failure("joint '" + joint.name +
                               "' needs finite limits with lower < upper, velocity > 0 and effort > 0");
      }
      m.limits_.lower[segment] = joint.limits->lower;
      m.limits_.upper[segment] = joint.limits->upper;
      m.limits_.velocity[segment] = joint.limits->velocity;
      m.limits_.effort[segment] = joint.limits->effort;
      accumulated = Pose::Identity();
      last_moving_index = static_cast<int>(i);
      after_last_joint.clear();
    } else if (joint.type == urdf::Joint::FIXED) {
      accumulated = accumulated * origin;
    } else {
      return Result::failure("joint '" + joint.name +
                             "' has an unsupported type (only revolute with limits, and fixed)");
    }
    if (path[i] == ft) {
      ft_index = static_cast<int>(i);
      if (segment >= 0 && segment < kJoints) {
        m.last_joint_to_ft_ = accumulated;
      }
    }
    MassProperties body;
    if (link.inertial) {
      body = transformed(toMassProperties(*link.inertial), accumulated);
      if (segment < 0) {
        m.base_fixed_body_ = combined(m.base_fixed_body_, body);
      } else if (segment < kJoints) {
        m.bodies_[static_cast<size_t>(segment)] = combined(m.bodies_[static_cast<size_t>(segment)], body);
      }
    }
    after_last_joint.emplace_back(accumulated, body);
  }
  if (segment + 1 != kJoints) {
    return Result::failure("expected " + std::to_string(kJoints) + " revolute joints between '" +
                           names.base + "' and '" + names.tool + "', found " + std::to_string(segment + 1));
  }
  for (size_t s = 0; s < kJoints; ++s) {
    // urdfdom drops an <inertial> it cannot parse and still returns the model; a moving segment
    // without mass is therefore treated as a broken description.
    const MassProperties &body = m.bodies_[s];
    if (!(body.mass > 0.0) || !std::isfinite(body.mass) || !body.com.allFinite() || !body.inertia.allFinite()) {
      return Result::failure("the links moved by joint '" + m.joint_names_[s] +
                             "' have no valid mass (missing or unparsable <inertial>)");
    }
  }
  if (ft_index < 0) {
    return Result::failure("F/T frame '" + names.ft_sensor + "' is not on the chain from '" + names.base +
                           "' to '" + names.tool + "'");
  }
  if (ft_index < last_moving_index) {
    return Result::failure("F/T frame '" + names.ft_sensor + "' must come after the last moving joint");
  }
  m.ft_to_tool_ = m.last_joint_to_ft_.inverse() * accumulated;
  const Pose ft_from_last_joint = m.last_joint_to_ft_.inverse();
  const size_t first_payload = static_cast<size_t>(ft_index - last_moving_index);
  for (size_t k = first_payload; k < after_last_joint.size(); ++k) {
    MassProperties body = after_last_joint[k].second;
    if (body.mass > 0.0) {
      // body is already in the last joint frame; express it in the F/T frame
      m.ft_payload_ = combined(m.ft_payload_, transformed(body, ft_from_last_joint));
    }
  }
  m.total_mass_kg_ = m.base_fixed_body_.mass;
  for (const auto &b : m.bodies_) {
    m.total_mass_kg_ += b.mass;
  }
  return m;
}

void ArmModel::forwardPass(const JointVector &q, Pass &pass) const {
  Pose t = Pose::Identity();
  for (size_t i = 0; i < kJoints; ++i) {
    t = t * parent_to_joint_[i];
    pass.axes[i] = t.linear() * axis_[i];
    t.linear() = t.linear() * Eigen::AngleAxisd(q[static_cast<Eigen::Index>(i)], axis_[i]).toRotationMatrix();
    pass.frames[i] = t;
  }
  pass.ft = t * last_joint_to_ft_;
  pass.tool = pass.ft * ft_to_tool_;
}

namespace {

// Angular velocity, angular acceleration of each moving link and linear acceleration of each
// joint origin, propagated from the (fixed) base: the forward pass of recursive Newton-Euler.
struct Motion {
  std::array<Eigen::Vector3d, kJoints> omega;
  std::array<Eigen::Vector3d, kJoints> alpha;
  std::array<Eigen::Vector3d, kJoints> origin_acc;
};

template <class PassT>
void motionPass(const PassT &pass, const JointVector &qd, const JointVector &qdd, Motion &m) {
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();
  Eigen::Vector3d alpha = Eigen::Vector3d::Zero();
  Eigen::Vector3d acc = Eigen::Vector3d::Zero();
  Eigen::Vector3d previous_origin = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < kJoints; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    const Eigen::Vector3d origin = pass.frames[i].translation();
    const Eigen::Vector3d d = origin - previous_origin;
    acc += alpha.cross(d) + omega.cross(omega.cross(d));
    const Eigen::Vector3d joint_rate = pass.axes[i] * qd[ii];
    alpha += pass.axes[i] * qdd[ii] + omega.cross(joint_rate);
    omega += joint_rate;
    m.omega[i] = omega;
    m.alpha[i] = alpha;
    m.origin_acc[i] = acc;
    previous_origin = origin;
  }
}

}  // namespace

void ArmModel::computeKinematics(const JointVector &q, const JointVector &qd, Kinematics &out) const {
  Pass pass;
  forwardPass(q, pass);
  out.joint_frames = pass.frames;
  out.ft_pose = pass.ft;
  out.tool_pose = pass.tool;
  const Eigen::Vector3d tip = pass.tool.translation();
  for (size_t i = 0; i < kJoints; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    out.jacobian.block<3, 1>(0, ii) = pass.axes[i].cross(tip - pass.frames[i].translation());
    out.jacobian.block<3, 1>(3, ii) = pass.axes[i];
  }
  Motion motion;
  motionPass(pass, qd, JointVector::Zero(), motion);
  const size_t last = kJoints - 1;
  const Eigen::Vector3d d = tip - pass.frames[last].translation();
  out.jacobian_dot_qdot.head<3>() =
      motion.origin_acc[last] + motion.alpha[last].cross(d) + motion.omega[last].cross(motion.omega[last].cross(d));
  out.jacobian_dot_qdot.tail<3>() = motion.alpha[last];
}

void ArmModel::jointFrames(const JointVector &q, std::array<Pose, kJoints> &frames) const {
  Pass pass;
  forwardPass(q, pass);
  frames = pass.frames;
}

Pose ArmModel::toolPose(const JointVector &q) const {
  Pass pass;
  forwardPass(q, pass);
  return pass.tool;
}

Pose ArmModel::ftPose(const JointVector &q) const {
  Pass pass;
  forwardPass(q, pass);
  return pass.ft;
}

Jacobian ArmModel::jacobian(const JointVector &q) const {
  Kinematics k;
  computeKinematics(q, JointVector::Zero(), k);
  return k.jacobian;
}

Vector6 ArmModel::jacobianDotQdot(const JointVector &q, const JointVector &qd) const {
  Kinematics k;
  computeKinematics(q, qd, k);
  return k.jacobian_dot_qdot;
}

Eigen::Vector3d ArmModel::centerOfMass(const JointVector &q) const {
  Pass pass;
  forwardPass(q, pass);
  Eigen::Vector3d moment = base_fixed_body_.mass * base_fixed_body_.com;
  for (size_t k = 0; k < kJoints; ++k) {
    moment += bodies_[k].mass * (pass.frames[k] * bodies_[k].com);
  }
  return total_mass_kg_ > 0.0 ? Eigen::Vector3d(moment / total_mass_kg_) : Eigen::Vector3d::Zero();
}

JointVector ArmModel::gravityTorques(const JointVector &q, const Eigen::Vector3d &gravity_base) const {
  Pass pass;
  forwardPass(q, pass);
  JointVector tau = JointVector::Zero();
  for (size_t k = 0; k < kJoints; ++k) {
    const Eigen::Vector3d com = pass.frames[k] * bodies_[k].com;
    const Eigen::Vector3d weight = bodies_[k].mass * gravity_base;
    for (size_t i = 0; i <= k; ++i) {
      tau[static_cast<Eigen::Index>(i)] -= pass.axes[i].dot((com - pass.frames[i].translation()).cross(weight));
    }
  }
  return tau;
}

Vector6 ArmModel::baseReactionWrench(const JointVector &q, const JointVector &qd, const JointVector &qdd,
                                     const Eigen::Vector3d &gravity_base, const Vector6 &tool_contact_wrench) const {
  Pass pass;
  forwardPass(q, pass);
  Motion motion;
  motionPass(pass, qd, qdd, motion);
  Eigen::Vector3d force = base_fixed_body_.mass * gravity_base;
  Eigen::Vector3d moment = base_fixed_body_.com.cross(force);
  for (size_t k = 0; k < kJoints; ++k) {
    const MassProperties &body = bodies_[k];
    const Eigen::Matrix3d &rotation = pass.frames[k].linear();
    const Eigen::Vector3d com = pass.frames[k] * body.com;
    const Eigen::Vector3d r = com - pass.frames[k].translation();
    const Eigen::Vector3d &w = motion.omega[k];
    const Eigen::Vector3d com_acc = motion.origin_acc[k] + motion.alpha[k].cross(r) + w.cross(w.cross(r));
    const Eigen::Matrix3d inertia = rotation * body.inertia * rotation.transpose();
    const Eigen::Vector3d f = body.mass * (gravity_base - com_acc);
    force += f;
    moment += com.cross(f) - inertia * motion.alpha[k] - w.cross(inertia * w);
  }
  const Eigen::Vector3d contactForce = tool_contact_wrench.head<3>();
  force += contactForce;
  moment += pass.tool.translation().cross(contactForce) + tool_contact_wrench.tail<3>();
  Vector6 wrench;
  wrench << force, moment;
  return wrench;
}

void ArmModel::evaluatePlant(const JointVector &q, const JointVector &qd, const JointVector &qdd,
                             const Eigen::Vector3d &gravity_base, const Vector6 &tool_contact_wrench,
                             PlantEvaluation &out, bool with_statics) const {
  Pass pass;
  forwardPass(q, pass);
  evaluatePass(pass, qd, qdd, gravity_base, tool_contact_wrench, out, with_statics);
}

void ArmModel::evaluatePlant(const Kinematics &kin, const JointVector &qd, const JointVector &qdd,
                             const Eigen::Vector3d &gravity_base, const Vector6 &tool_contact_wrench,
                             PlantEvaluation &out, bool with_statics) const {
  Pass pass;
  pass.frames = kin.joint_frames;
  for (size_t i = 0; i < kJoints; ++i) pass.axes[i] = kin.joint_frames[i].linear() * axis_[i];  // a joint's axis is fixed in its frame
  pass.ft = kin.ft_pose;
  pass.tool = kin.tool_pose;
  evaluatePass(pass, qd, qdd, gravity_base, tool_contact_wrench, out, with_statics);
}

void ArmModel::evaluatePass(const Pass &pass, const JointVector &qd, const JointVector &qdd,
                            const Eigen::Vector3d &gravity_base, const Vector6 &tool_contact_wrench,
                            PlantEvaluation &out, bool with_statics) const {
  Motion motion;
  motionPass(pass, qd, qdd, motion);
  out.tool_pose = pass.tool;
  out.ft_pose = pass.ft;
  const Eigen::Vector3d tip = pass.tool.translation();
  out.tip_velocity.setZero();
  if (with_statics) out.gravity_torques.setZero();
  Eigen::Vector3d force = base_fixed_body_.mass * gravity_base;
  Eigen::Vector3d moment = base_fixed_body_.com.cross(force);
  Eigen::Vector3d first_moment = base_fixed_body_.mass * base_fixed_body_.com;
  std::array<Eigen::Vector3d, kJoints> coms;
  std::array<Eigen::Matrix3d, kJoints> inertias;
  for (size_t k = 0; k < kJoints; ++k) {
    const auto kk = static_cast<Eigen::Index>(k);
    out.tip_velocity += pass.axes[k].cross(tip - pass.frames[k].translation()) * qd[kk];
    const MassProperties &body = bodies_[k];
    const Eigen::Matrix3d &rotation = pass.frames[k].linear();
    const Eigen::Vector3d com = pass.frames[k] * body.com;
    coms[k] = com;
    first_moment += body.mass * com;
    const Eigen::Vector3d r = com - pass.frames[k].translation();
    const Eigen::Vector3d &w = motion.omega[k];
    const Eigen::Vector3d com_acc = motion.origin_acc[k] + motion.alpha[k].cross(r) + w.cross(w.cross(r));
    inertias[k] = rotation * body.inertia * rotation.transpose();
    const Eigen::Vector3d f = body.mass * (gravity_base - com_acc);
    force += f;
    moment += com.cross(f) - inertias[k] * motion.alpha[k] - w.cross(inertias[k] * w);
    if (!with_statics) continue;
    const Eigen::Vector3d weight = body.mass * gravity_base;
    for (size_t i = 0; i <= k; ++i) {
      out.gravity_torques[static_cast<Eigen::Index>(i)] -= pass.axes[i].dot((com - pass.frames[i].translation()).cross(weight));
    }
  }
  const Eigen::Vector3d contactForce = tool_contact_wrench.head<3>();
  force += contactForce;
  moment += tip.cross(contactForce) + tool_contact_wrench.tail<3>();
  out.reaction << force, moment;

  MassProperties &c = out.composite;
  c.mass = total_mass_kg_;
  c.com = total_mass_kg_ > 0.0 ? Eigen::Vector3d(first_moment / total_mass_kg_) : Eigen::Vector3d::Zero();
  if (!with_statics) return;
  c.inertia = base_fixed_body_.inertia + parallelAxis(base_fixed_body_.mass, base_fixed_body_.com - c.com);
  for (size_t k = 0; k < kJoints; ++k) {
    c.inertia += inertias[k] + parallelAxis(bodies_[k].mass, coms[k] - c.com);
  }
}

}  // namespace omnindt::arm
