#pragma once
// The inspection plan: the structure (lib/sortie/Structure), its condition-monitoring locations
// (points with nominal and minimum thickness and earlier readings), per-point overrides and the
// sortie's limits, read from YAML (format: lib/sortie/README.md, example:
// ROMFS/sortie/two_walls.plan.yaml).
//
// Validation is complete before anything flies: unknown keys, wrong types, missing fields, a
// point off or behind its surface or outside its extent, a missing or disagreeing normal, a
// negative thickness, t_required above nominal, readings in the future of the survey... each
// refused with "<file>:<line>:<column>: <what is wrong>" (yaml-cpp's mark of the offending node).

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sortie/Corrosion.hpp"
#include "sortie/Structure.hpp"
#include "util/Expected.hpp"

namespace omnindt::sortie {

struct PlanPoint {
  std::string id;       // CML name
  std::string surface;  // id of its Surface
  size_t surface_index{0};
  Eigen::Vector3d position{Eigen::Vector3d::Zero()};  // on the surface, NED [m]
  Eigen::Vector3d normal{-Eigen::Vector3d::UnitX()};  // outward, unit (the surface's, checked)
  double nominal_mm{0.0};
  double t_required_mm{0.0};      // minimum allowed
  std::vector<Reading> readings;  // earlier surveys
  double force_n{0.0};            // the contact force (the plan default unless overridden)
  double standoff_m{0.0};         // probe tip at home to the surface before the cycle
  int line{0};                    // where the point starts in the file (1-based), for messages
};

struct SortieLimits {
  double battery_reserve{0.25};  // remaining fraction that must be left on landing
  double max_wind_m_s{8.0};      // m/s: wind estimate above this ends the sortie
  double time_budget_s{1200.0};  // s from take-off to landing
};

struct FlightSettings {
  double takeoff_altitude_m{1.5};  // m above home
  double clearance_m{1.0};         // m: the path keeps this from the structure
  double cruise_speed_m_s{1.0};    // m/s along the path
  int max_tries{3};                // NDT cycles per point before it is skipped
  double reseat_offset_m{0.01};    // m: a retry moves the standoff pose this far along the surface
  bool nearest_next{false};        // false: the listed order; true: nearest unvisited point next
};

struct ReportSettings {
  double max_interval_years{10.0};        // next inspection at most this far from the survey
  double flag_remaining_life_years{4.0};  // years: a shorter remaining life is flagged
};

struct InspectionPlan {
  std::string name;
  std::string source;  // the file it was read from
  std::optional<Date> installed;  // nominal thickness at this date is the initial reading
  std::vector<Surface> structure;
  std::vector<PlanPoint> points;
  SortieLimits limits;
  FlightSettings flight;
  ReportSettings report;
};

// `name` is used in messages (the file path).
Expected<InspectionPlan> parsePlan(const std::string &yaml_text, const std::string &name);
Expected<InspectionPlan> loadPlan(const std::string &path);

// The SITL world's truth, kept apart from the plan: the true thickness at each point (a
// corroded point reads thinner) and away from every point. Format: lib/sortie/README.md.
struct WorldTruth {
  std::string plan;  // the plan file it belongs to (relative to the truth file or ROMFS)
  double default_thickness_mm{0.0};  // mm, away from every point
  double point_radius_m{0.1};        // m: within this of a point the point's thickness is read
  std::vector<std::pair<std::string, double>> thickness_mm;  // point id -> mm
};
Expected<WorldTruth> parseTruth(const std::string &yaml_text, const std::string &name);
Expected<WorldTruth> loadTruth(const std::string &path);

}  // namespace omnindt::sortie
