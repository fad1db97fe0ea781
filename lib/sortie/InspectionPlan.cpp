#include "sortie/InspectionPlan.hpp"

#include <cmath>
#include <fstream>
#include <initializer_list>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

namespace omnindt::sortie {

namespace {

constexpr double kOnSurfaceTolerance = 0.02;  // m: a point within this of its surface is on it
constexpr double kNormalToleranceDeg = 5.0;   // the point's normal against the surface's
constexpr double kMaxThickness = 500.0;       // mm (the gauge's range)

// Thrown inside the parser only (yaml-cpp throws too); parsePlan turns both into an Expected.
struct PlanError {
  std::string message;
};

class Reader {
 public:
  explicit Reader(std::string name) : name_(std::move(name)) {}

  [[noreturn]] void fail(const YAML::Node &at, const std::string &what) const {
    const YAML::Mark m = at.Mark();
    std::ostringstream s;
    s << name_;
    if (m.line >= 0) s << ':' << m.line + 1 << ':' << m.column + 1;
    s << ": " << what;
    throw PlanError{s.str()};
  }
  [[noreturn]] void failKey(const YAML::Node &map, const std::string &key, const std::string &what) const {
    for (const auto &kv : map) {
      if (kv.first.as<std::string>() == key) fail(kv.first, what);
    }
    fail(map, what);
  }

  void requireMap(const YAML::Node &n, const std::string &what) const {
    if (!n.IsMap()) fail(n, what + " must be a mapping (key: value)");
  }
  // Every key of `map` must be one of `allowed`.
  void keys(const YAML::Node &map, const std::string &what, std::initializer_list<const char *> allowed) const {
    std::set<std::string> seen;
    for (const auto &kv : map) {
      if (!kv.first.IsScalar()) fail(kv.first, what + ": keys must be plain names");
      const std::string key = kv.first.as<std::string>();
      bool known = false;
      for (const char *a : allowed) known = known || key == a;
      if (!known) {
        std::string list;
        for (const char *a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        fail(kv.first, "unknown key '" + key + "' in " + what + " (known: " + list + ")");
      }
      if (!seen.insert(key).second) fail(kv.first, "duplicate key '" + key + "' in " + what);
    }
  }
  YAML::Node need(const YAML::Node &map, const char *key, const std::string &what) const {
    const YAML::Node n = map[key];
    if (!n) fail(map, what + ": missing '" + key + "'");
    return n;
  }
  double number(const YAML::Node &n, const std::string &what) const {
    if (!n.IsScalar()) fail(n, what + " must be a number");
    double v = 0;
    if (!YAML::convert<double>::decode(n, v) || !std::isfinite(v)) fail(n, what + " must be a finite number");
    return v;
  }
  double number(const YAML::Node &map, const char *key, const std::string &what, std::optional<double> fallback) const {
    const YAML::Node n = map[key];
    if (!n) {
      if (!fallback) fail(map, what + ": missing '" + key + "'");
      return *fallback;
    }
    return number(n, what + " " + key);
  }
  double positive(const YAML::Node &map, const char *key, const std::string &what, std::optional<double> fallback) const {
    const double v = number(map, key, what, fallback);
    if (!(v > 0.0)) failKey(map, key, what + " " + key + " must be > 0 (is " + format(v) + ")");
    return v;
  }
  std::string text(const YAML::Node &n, const std::string &what) const {
    if (!n.IsScalar() || n.Scalar().empty()) fail(n, what + " must be a non-empty text");
    return n.Scalar();
  }
  Eigen::Vector3d vec3(const YAML::Node &n, const std::string &what) const {
    if (!n.IsSequence() || n.size() != 3) fail(n, what + " must be [north, east, down]");
    return {number(n[0], what + " north"), number(n[1], what + " east"), number(n[2], what + " down")};
  }
  Date date(const YAML::Node &n, const std::string &what) const {
    const Expected<Date> d = parseDate(text(n, what));
    if (!d) fail(n, what + ": " + d.error());
    return d.value();
  }
  static std::string format(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }

 private:
  std::string name_;
};

Surface readSurface(const Reader &r, const YAML::Node &n) {
  r.requireMap(n, "a structure entry");
  Surface s;
  s.id = r.text(r.need(n, "id", "structure entry"), "structure id");
  const std::string what = "surface '" + s.id + "'";
  const std::string type = r.text(r.need(n, "type", what), what + " type");
  if (type == "wall") {
    r.keys(n, what + " (wall)", {"id", "type", "center", "normal", "width", "height"});
    s.kind = Surface::Kind::kWall;
    s.wall.center = r.vec3(r.need(n, "center", what), what + " center");
    const YAML::Node normal = r.need(n, "normal", what);
    const Eigen::Vector3d v = r.vec3(normal, what + " normal");
    if (v.norm() < 1e-6) r.fail(normal, what + " normal must not be zero");
    if (std::abs(v.normalized().z()) > 1e-3) r.fail(normal, what + " normal must be horizontal (walls are vertical)");
    s.wall.normal = v.normalized();
    s.wall.width_m = r.positive(n, "width", what, std::nullopt);
    s.wall.height_m = r.positive(n, "height", what, std::nullopt);
  } else if (type == "cylinder") {
    r.keys(n, what + " (cylinder)", {"id", "type", "axis", "radius", "top", "bottom"});
    s.kind = Surface::Kind::kCylinder;
    const YAML::Node axis = r.need(n, "axis", what);
    if (!axis.IsSequence() || axis.size() != 2) r.fail(axis, what + " axis must be [north, east] of the vertical axis");
    s.cylinder.axis = {r.number(axis[0], what + " axis north"), r.number(axis[1], what + " axis east")};
    s.cylinder.radius_m = r.positive(n, "radius", what, std::nullopt);
    s.cylinder.top_m = r.number(n, "top", what, std::nullopt);
    s.cylinder.bottom_m = r.number(n, "bottom", what, std::nullopt);
    if (!(s.cylinder.top_m < s.cylinder.bottom_m)) {
      r.failKey(n, "top", what + ": top (down coordinate) must be above bottom, i.e. smaller");
    }
  } else {
    r.fail(n["type"], what + ": unknown type '" + type + "' (wall or cylinder)");
  }
  return s;
}

PlanPoint readPoint(const Reader &r, const YAML::Node &n, const InspectionPlan &plan, double default_force,
                    double default_standoff) {
  r.requireMap(n, "a point");
  PlanPoint p;
  p.line = n.Mark().line + 1;
  p.id = r.text(r.need(n, "id", "point"), "point id");
  const std::string what = "point '" + p.id + "'";
  r.keys(n, what, {"id", "surface", "position", "normal", "nominal", "t_required", "readings", "force", "standoff"});
  const YAML::Node surface_node = r.need(n, "surface", what);
  p.surface = r.text(surface_node, what + " surface");
  bool found = false;
  for (size_t i = 0; i < plan.structure.size(); ++i) {
    if (plan.structure[i].id == p.surface) {
      p.surface_index = i;
      found = true;
    }
  }
  if (!found) r.fail(surface_node, what + ": no surface '" + p.surface + "' in the structure");
  const Surface &s = plan.structure[p.surface_index];

  const YAML::Node position_node = r.need(n, "position", what);
  p.position = r.vec3(position_node, what + " position");
  const double d = s.signedDistance(p.position);
  if (d < -kOnSurfaceTolerance) {
    r.fail(position_node, what + " is " + Reader::format(std::round(-d * 1000.0) / 1000.0) + " m behind surface '" +
                             s.id + "' (on it: within " + Reader::format(kOnSurfaceTolerance) + " m)");
  }
  if (d > kOnSurfaceTolerance) {
    r.fail(position_node, what + " is " + Reader::format(std::round(d * 1000.0) / 1000.0) + " m in front of surface '" +
                             s.id + "', not on it (tolerance " + Reader::format(kOnSurfaceTolerance) + " m)");
  }
  const double outside = s.outsideExtent(p.position);
  if (outside > kOnSurfaceTolerance) {
    r.fail(position_node, what + " lies " + Reader::format(std::round(outside * 1000.0) / 1000.0) +
                             " m outside the extent of surface '" + s.id + "'");
  }
  const YAML::Node normal_node = n["normal"];
  if (!normal_node) r.fail(n, what + ": missing 'normal' (the outward surface normal at the point)");
  const Eigen::Vector3d normal = r.vec3(normal_node, what + " normal");
  if (normal.norm() < 1e-6) r.fail(normal_node, what + " normal must not be zero");
  p.normal = normal.normalized();
  const Eigen::Vector3d expected = s.normalAt(p.position);
  const double angle = std::acos(std::clamp(p.normal.dot(expected), -1.0, 1.0)) * 180.0 / M_PI;
  if (angle > kNormalToleranceDeg) {
    r.fail(normal_node, what + " normal is " + Reader::format(std::round(angle)) + " deg from the outward normal of '" +
                           s.id + "' (" + Reader::format(expected.x()) + ", " + Reader::format(expected.y()) + ", " +
                           Reader::format(expected.z()) + "); a normal into the surface points behind it");
  }
  p.normal = expected;  // the surface's exact normal: the point's only has to agree with it

  auto thickness = [&](const YAML::Node &node, const std::string &label) {
    const double t = r.number(node, label);
    if (t < 0.0) r.fail(node, label + " must not be negative (is " + Reader::format(t) + " mm)");
    if (t == 0.0 || t > kMaxThickness) r.fail(node, label + " must be in (0, " + Reader::format(kMaxThickness) + "] mm");
    return t;
  };
  const YAML::Node nominal_node = r.need(n, "nominal", what);
  p.nominal_mm = thickness(nominal_node, what + " nominal");
  const YAML::Node required_node = r.need(n, "t_required", what);
  p.t_required_mm = thickness(required_node, what + " t_required");
  if (p.t_required_mm >= p.nominal_mm) r.fail(required_node, what + ": t_required must be below the nominal thickness");
  if (const YAML::Node readings = n["readings"]) {
    if (!readings.IsSequence()) r.fail(readings, what + " readings must be a list of {date, thickness}");
    for (const YAML::Node &rd : readings) {
      r.requireMap(rd, what + " reading");
      r.keys(rd, what + " reading", {"date", "thickness"});
      Reading reading;
      reading.date = r.date(r.need(rd, "date", what + " reading"), what + " reading date");
      reading.thickness_mm = thickness(r.need(rd, "thickness", what + " reading"), what + " reading thickness");
      for (const Reading &other : p.readings) {
        if (other.date == reading.date) r.fail(rd, what + ": two readings on " + toString(reading.date));
      }
      if (plan.installed && reading.date < *plan.installed) {
        r.fail(rd, what + ": reading of " + toString(reading.date) + " is before the installation date");
      }
      p.readings.push_back(reading);
    }
  }
  p.force_n = r.positive(n, "force", what, default_force);
  p.standoff_m = r.number(n, "standoff", what, default_standoff);
  if (p.standoff_m < 0.0 || p.standoff_m > 0.2) r.failKey(n, "standoff", what + " standoff must be in [0, 0.2] m");
  return p;
}

InspectionPlan readPlan(const Reader &r, const YAML::Node &root) {
  r.requireMap(root, "the plan");
  r.keys(root, "the plan", {"name", "installed", "structure", "points", "defaults", "limits", "flight", "report"});
  InspectionPlan plan;
  plan.name = r.text(r.need(root, "name", "the plan"), "plan name");
  if (const YAML::Node installed = root["installed"]) plan.installed = r.date(installed, "installed");

  const YAML::Node structure = r.need(root, "structure", "the plan");
  if (!structure.IsSequence() || structure.size() == 0) {
    r.failKey(root, "structure", "structure must be a non-empty list of surfaces");
  }
  for (const YAML::Node &n : structure) {
    Surface s = readSurface(r, n);
    for (const Surface &other : plan.structure) {
      if (other.id == s.id) r.fail(n, "duplicate surface id '" + s.id + "'");
    }
    plan.structure.push_back(std::move(s));
  }

  double force = 3.5, standoff = 0.02;
  if (const YAML::Node d = root["defaults"]) {
    r.requireMap(d, "defaults");
    r.keys(d, "defaults", {"force", "standoff"});
    force = r.positive(d, "force", "defaults", force);
    standoff = r.number(d, "standoff", "defaults", standoff);
    if (standoff < 0.0 || standoff > 0.2) r.failKey(d, "standoff", "defaults standoff must be in [0, 0.2] m");
  }
  if (const YAML::Node l = root["limits"]) {
    r.requireMap(l, "limits");
    r.keys(l, "limits", {"battery_reserve", "max_wind", "time_budget"});
    plan.limits.battery_reserve = r.number(l, "battery_reserve", "limits", plan.limits.battery_reserve);
    if (!(plan.limits.battery_reserve >= 0.0 && plan.limits.battery_reserve < 1.0)) {
      r.failKey(l, "battery_reserve", "limits battery_reserve must be a fraction in [0, 1)");
    }
    plan.limits.max_wind_m_s = r.positive(l, "max_wind", "limits", plan.limits.max_wind_m_s);
    plan.limits.time_budget_s = r.positive(l, "time_budget", "limits", plan.limits.time_budget_s);
  }
  if (const YAML::Node f = root["flight"]) {
    r.requireMap(f, "flight");
    r.keys(f, "flight", {"takeoff_altitude", "clearance", "cruise_speed", "max_tries", "reseat_offset", "order"});
    FlightSettings &s = plan.flight;
    s.takeoff_altitude_m = r.positive(f, "takeoff_altitude", "flight", s.takeoff_altitude_m);
    s.clearance_m = r.positive(f, "clearance", "flight", s.clearance_m);
    s.cruise_speed_m_s = r.positive(f, "cruise_speed", "flight", s.cruise_speed_m_s);
    if (s.cruise_speed_m_s > 3.0) r.failKey(f, "cruise_speed", "flight cruise_speed must be <= 3 m/s");
    const double tries = r.number(f, "max_tries", "flight", s.max_tries);
    if (tries < 1 || tries > 10 || tries != std::round(tries)) r.failKey(f, "max_tries", "flight max_tries must be 1..10");
    s.max_tries = static_cast<int>(tries);
    s.reseat_offset_m = r.number(f, "reseat_offset", "flight", s.reseat_offset_m);
    if (s.reseat_offset_m < 0.0 || s.reseat_offset_m > 0.1) r.failKey(f, "reseat_offset", "flight reseat_offset must be in [0, 0.1] m");
    if (const YAML::Node order = f["order"]) {
      const std::string o = r.text(order, "flight order");
      if (o != "listed" && o != "nearest") r.fail(order, "flight order must be 'listed' or 'nearest'");
      s.nearest_next = o == "nearest";
    }
  }
  if (const YAML::Node rep = root["report"]) {
    r.requireMap(rep, "report");
    r.keys(rep, "report", {"max_interval_years", "flag_remaining_life_years"});
    plan.report.max_interval_years = r.positive(rep, "max_interval_years", "report", plan.report.max_interval_years);
    plan.report.flag_remaining_life_years = r.positive(rep, "flag_remaining_life_years", "report", plan.report.flag_remaining_life_years);
  }

  const YAML::Node points = r.need(root, "points", "the plan");
  if (!points.IsSequence() || points.size() == 0) r.failKey(root, "points", "points must be a non-empty list");
  for (const YAML::Node &n : points) {
    PlanPoint p = readPoint(r, n, plan, force, standoff);
    for (const PlanPoint &other : plan.points) {
      if (other.id == p.id) r.fail(n, "duplicate point id '" + p.id + "' (first on line " + std::to_string(other.line) + ")");
    }
    plan.points.push_back(std::move(p));
  }
  return plan;
}

std::string readFile(const std::string &path, bool &ok) {
  std::ifstream in(path);
  ok = static_cast<bool>(in);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

template <class T, class F>
Expected<T> guarded(const std::string &name, F &&f) {
  try {
    return f();
  } catch (const PlanError &e) {
    return Expected<T>::failure(e.message);
  } catch (const YAML::Exception &e) {
    std::ostringstream s;
    s << name;
    if (e.mark.line >= 0) s << ':' << e.mark.line + 1 << ':' << e.mark.column + 1;
    s << ": " << e.msg;
    return Expected<T>::failure(s.str());
  }
}

}  // namespace

Expected<InspectionPlan> parsePlan(const std::string &yaml_text, const std::string &name) {
  return guarded<InspectionPlan>(name, [&] {
    const Reader r(name);
    InspectionPlan plan = readPlan(r, YAML::Load(yaml_text));
    plan.source = name;
    return plan;
  });
}

Expected<InspectionPlan> loadPlan(const std::string &path) {
  bool ok = false;
  const std::string text = readFile(path, ok);
  if (!ok) return Expected<InspectionPlan>::failure(path + ": cannot be read");
  return parsePlan(text, path);
}

Expected<WorldTruth> parseTruth(const std::string &yaml_text, const std::string &name) {
  return guarded<WorldTruth>(name, [&] {
    const Reader r(name);
    const YAML::Node root = YAML::Load(yaml_text);
    r.requireMap(root, "the world truth");
    r.keys(root, "the world truth", {"plan", "default_thickness", "point_radius", "thickness"});
    WorldTruth t;
    t.plan = r.text(r.need(root, "plan", "the world truth"), "plan");
    t.default_thickness_mm = r.positive(root, "default_thickness", "the world truth", std::nullopt);
    t.point_radius_m = r.positive(root, "point_radius", "the world truth", t.point_radius_m);
    const YAML::Node th = r.need(root, "thickness", "the world truth");
    r.requireMap(th, "thickness");
    for (const auto &kv : th) {
      const std::string id = r.text(kv.first, "point id");
      const double mm = r.number(kv.second, "thickness of '" + id + "'");
      if (!(mm > 0.0)) r.fail(kv.second, "thickness of '" + id + "' must be > 0 mm");
      t.thickness_mm.emplace_back(id, mm);
    }
    return t;
  });
}

Expected<WorldTruth> loadTruth(const std::string &path) {
  bool ok = false;
  const std::string text = readFile(path, ok);
  if (!ok) return Expected<WorldTruth>::failure(path + ": cannot be read");
  return parseTruth(text, path);
}

}  // namespace omnindt::sortie
