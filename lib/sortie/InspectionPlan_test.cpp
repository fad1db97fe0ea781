// The inspection plan: the bundled example loads; every malformed plan is refused with a message
// naming its file, line and what is wrong.
#include <gtest/gtest.h>

#include <string>

#include "sortie/InspectionPlan.hpp"

using namespace omnindt::sortie;

namespace {

const std::string kExample = std::string(OMNINDT_ROMFS) + "/sortie/two_walls.plan.yaml";

// A small valid plan; each test breaks one thing. Line numbers are those of this text.
std::string plan(const std::string &point_lines, const std::string &extra = "") {
  return "name: test\n"                                           // 1
         "structure:\n"                                           // 2
         "  - id: wall\n"                                         // 3
         "    type: wall\n"                                       // 4
         "    center: [4, 0, -2]\n"                               // 5
         "    normal: [-1, 0, 0]\n"                               // 6
         "    width: 4\n"                                         // 7
         "    height: 4\n"                                        // 8
         "  - id: tank\n"                                         // 9
         "    type: cylinder\n"                                   // 10
         "    axis: [0, 10]\n"                                    // 11
         "    radius: 3\n"                                        // 12
         "    top: -5\n"                                          // 13
         "    bottom: 0\n" +                                      // 14
         extra +
         "points:\n" + point_lines;
}

const char *kGoodPoint =
    "  - id: P1\n"                     // 16
    "    surface: wall\n"              // 17
    "    position: [4, 1, -1.5]\n"     // 18
    "    normal: [-1, 0, 0]\n"         // 19
    "    nominal: 12.7\n"              // 20
    "    t_required: 9.5\n";           // 21

void expectRefused(const std::string &text, const std::string &where, const std::string &what) {
  const auto p = parsePlan(text, "plan.yaml");
  ASSERT_FALSE(p) << "accepted:\n" << text;
  EXPECT_NE(p.error().find("plan.yaml:" + where), std::string::npos) << p.error();
  EXPECT_NE(p.error().find(what), std::string::npos) << p.error();
}

}  // namespace

TEST(SortiePlan, TheBundledExampleLoads) {
  const auto p = loadPlan(kExample);
  ASSERT_TRUE(p) << p.error();
  const InspectionPlan &plan = p.value();
  EXPECT_EQ(plan.structure.size(), 2u);
  ASSERT_EQ(plan.points.size(), 10u);
  EXPECT_EQ(plan.points[0].id, "S-01");
  EXPECT_EQ(plan.points[3].force_n, 3.0);     // override
  EXPECT_EQ(plan.points[0].force_n, 3.5);     // default
  EXPECT_EQ(plan.points[5].standoff_m, 0.03);
  EXPECT_EQ(plan.points[6].surface_index, 1u);
  EXPECT_EQ(plan.points[1].readings.size(), 2u);
  EXPECT_EQ(plan.limits.battery_reserve, 0.30);
  EXPECT_EQ(plan.limits.time_budget_s, 900.0);
  EXPECT_EQ(toString(*plan.installed), "2012-06-01");
  const auto truth = loadTruth(std::string(OMNINDT_ROMFS) + "/sortie/two_walls.truth.yaml");
  ASSERT_TRUE(truth) << truth.error();
  EXPECT_EQ(truth.value().thickness_mm.size(), 10u);
}

TEST(SortiePlan, AValidPointOnACylinder) {
  const auto p = parsePlan(plan(std::string(kGoodPoint) +
                                "  - {id: T1, surface: tank, position: [0, 7, -2], normal: [0, -1, 0], nominal: 8, "
                                "t_required: 5, force: 3, standoff: 0.05}\n"),
                           "plan.yaml");
  ASSERT_TRUE(p) << p.error();
  EXPECT_EQ(p.value().points[1].normal, Eigen::Vector3d(0, -1, 0));
  EXPECT_EQ(p.value().points[1].standoff_m, 0.05);
}

TEST(SortiePlan, UnknownKeyIsRefusedAtItsLine) {
  std::string points = kGoodPoint;
  points += "    colour: red\n";  // 22
  expectRefused(plan(points), "22:5", "unknown key 'colour' in point 'P1'");
  expectRefused(plan(kGoodPoint, "speed: 3\n"), "15:1", "unknown key 'speed' in the plan");
  expectRefused(plan(kGoodPoint, "limits:\n  battery_reserv: 0.3\n"), "16:3", "unknown key 'battery_reserv' in limits");
}

TEST(SortiePlan, APointBehindTheWallIsRefused) {
  std::string points = kGoodPoint;
  points.replace(points.find("[4, 1, -1.5]"), 12, "[4.3, 1, -1.5]");
  expectRefused(plan(points), "18:15", "point 'P1' is 0.3 m behind surface 'wall'");
  std::string front = kGoodPoint;
  front.replace(front.find("[4, 1, -1.5]"), 12, "[3.5, 1, -1.5]");
  expectRefused(plan(front), "18:15", "0.5 m in front of surface 'wall'");
  std::string outside = kGoodPoint;
  outside.replace(outside.find("[4, 1, -1.5]"), 12, "[4, 5, -1.5]");
  expectRefused(plan(outside), "18:15", "outside the extent of surface 'wall'");
  expectRefused(plan("  - {id: T1, surface: tank, position: [0, 8, -2], normal: [0, -1, 0], nominal: 8, t_required: 5}\n"),
                "16:39", "point 'T1' is 1 m behind surface 'tank'");
}

TEST(SortiePlan, AMissingOrWrongNormalIsRefused) {
  std::string points = kGoodPoint;
  points.erase(points.find("    normal"), std::string("    normal: [-1, 0, 0]\n").size());
  expectRefused(plan(points), "16:5", "point 'P1': missing 'normal'");
  std::string inward = kGoodPoint;
  inward.replace(inward.find("[-1, 0, 0]"), 10, "[1, 0, 0]");
  expectRefused(plan(inward), "19:13", "normal is 180 deg from the outward normal of 'wall'");
}

TEST(SortiePlan, ANegativeThicknessIsRefused) {
  std::string points = kGoodPoint;
  points.replace(points.find("nominal: 12.7"), 13, "nominal: -12.7");
  expectRefused(plan(points), "20:14", "point 'P1' nominal must not be negative (is -12.7 mm)");
  std::string reading = std::string(kGoodPoint) + "    readings:\n      - {date: 2020-01-01, thickness: -1}\n";
  expectRefused(plan(reading), "23:39", "reading thickness must not be negative");
  std::string required = kGoodPoint;
  required.replace(required.find("t_required: 9.5"), 15, "t_required: 13");
  expectRefused(plan(required), "21:17", "t_required must be below the nominal thickness");
}

TEST(SortiePlan, OtherMistakesNameTheirLine) {
  expectRefused(plan(std::string(kGoodPoint) + kGoodPoint), "22:5", "duplicate point id 'P1' (first on line 16)");
  std::string surface = kGoodPoint;
  surface.replace(surface.find("surface: wall"), 13, "surface: roof");
  expectRefused(plan(surface), "17:14", "no surface 'roof'");
  std::string date = std::string(kGoodPoint) + "    readings:\n      - {date: 2020-02-30, thickness: 12}\n";
  expectRefused(plan(date), "23:16", "is not a date");
  std::string text = std::string(kGoodPoint);
  text.replace(text.find("nominal: 12.7"), 13, "nominal: thick");
  expectRefused(plan(text), "20:14", "point 'P1' nominal must be a finite number");
  expectRefused("name: x\nstructure: [\n", "", "plan.yaml:");  // a YAML syntax error carries its mark too
  expectRefused(plan(""), "15:", "points must be a non-empty list");
  const auto missing = loadPlan("/nonexistent/plan.yaml");
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().find("cannot be read"), std::string::npos);
}
