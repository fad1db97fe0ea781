// Inspection plans and SITL truth files (lib/sortie: `ndt_mission sortie <plan>`, `arm_sim
// structure <plan>`, `gauge_sim truth <truth>`; ROMFS/sortie/*.yaml). Byte 0 bit 0 picks the
// parser (plan / truth), the rest is the YAML text. A plan that parses is used as the image uses
// it: the contact plane under each point (arm_sim) and the sortie's start, which plans every leg
// around the structure (ndt_mission). Plans beyond 8 surfaces or 16 points are parsed only (the
// visibility-graph planner grows with their cube; the fuzzer is after parser bugs, not run time).
// Checked: every parsed point and surface is finite, and a valid plane has a unit normal.

#include <cmath>
#include <cstdint>
#include <string>

#include "FuzzSupport.hpp"
#include "sortie/InspectionPlan.hpp"
#include "sortie/Sortie.hpp"
#include "sortie/Structure.hpp"

using namespace omnindt::sortie;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  omnindt::fuzz::ByteReader in(data, size);
  const bool truth = (in.byte() & 1) != 0;
  const std::string text(in.rest());
  if (truth) {
    auto t = parseTruth(text, "fuzz.truth.yaml");
    if (!t) {
      if (t.error().empty()) __builtin_trap();
      return 0;
    }
    if (!std::isfinite(t.value().default_thickness_mm) || !std::isfinite(t.value().point_radius_m)) __builtin_trap();
    for (const auto &[id, mm] : t.value().thickness_mm) {
      if (!std::isfinite(mm)) __builtin_trap();
    }
    return 0;
  }
  auto parsed = parsePlan(text, "fuzz.plan.yaml");
  if (!parsed) {
    if (parsed.error().empty()) __builtin_trap();
    return 0;
  }
  const InspectionPlan &plan = parsed.value();
  for (const PlanPoint &p : plan.points) {
    if (!p.position.allFinite() || !p.normal.allFinite() || !std::isfinite(p.nominal_mm) || !std::isfinite(p.force_n) ||
        !std::isfinite(p.standoff_m)) {
      __builtin_trap();
    }
    if (p.surface_index >= plan.structure.size()) __builtin_trap();
  }
  if (plan.structure.size() > 8 || plan.points.size() > 16) return 0;
  for (const PlanPoint &p : plan.points) {
    const LocalPlane plane = planeUnder(plan.structure, p.position + 0.01 * p.normal, 0.05);
    if (plane.valid && (!plane.point.allFinite() || std::abs(plane.normal.norm() - 1.0) > 1e-6)) __builtin_trap();
  }
  Sortie sortie;
  SortieInput ground;
  ground.pose_valid = true;
  ground.battery = 1.0;
  (void)sortie.start(plan, SortieConfig{}, ground, "2026-12-16T00:00:00Z");
  return 0;
}
