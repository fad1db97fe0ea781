// Scenario parser (valid file, every kind of malformed line with its line number) and player.
#include "rc_sim/RcScenario.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

using namespace rc_sim;

namespace {

std::string parseError(const std::string &text) {
  const omnindt::Expected<Scenario> parsed = parseScenario(text, "bad.scenario");
  EXPECT_FALSE(parsed) << text;
  return parsed.error();
}

}  // namespace

TEST(ScenarioParser, ValidFileWithEveryAction) {
  const std::string text =
      "# header comment\n"
      "\n"
      "t=0 center\n"
      "t=2.0 arm          # trailing comment\n"
      "t=3 takeoff 1.5\n"
      "t=+5 sticks pitch=0.6 roll=-0.2\n"
      "t=8.5 sticks throttle=1 yaw=-1\n"
      "t=9 mode hold\n"
      "t=10 ndt on\n"
      "t=10 kill off\n"
      "t=11 aux6 -0.5\n"
      "t=12 rc_loss 2.0\n"
      "t=20 rc_loss\n"
      "t=21 rc_resume\n"
      "t=22 takeoff\n"
      "\tt=30   land\r\n"
      "t=31 disarm\n"
      "t=31 end\n";
  const omnindt::Expected<Scenario> parsed = parseScenario(text, "ok.scenario");
  ASSERT_TRUE(parsed) << parsed.error();
  const Scenario &s = parsed.value();
  ASSERT_EQ(s.events.size(), 16u);
  EXPECT_EQ(s.events[0].action, Action::kCenter);
  EXPECT_EQ(s.events[0].line, 3);
  EXPECT_EQ(s.events[1].action, Action::kArm);
  EXPECT_DOUBLE_EQ(s.events[1].t_s, 2.0);
  EXPECT_EQ(s.events[2].action, Action::kTakeoff);
  EXPECT_FLOAT_EQ(s.events[2].value, 1.5f);
  EXPECT_DOUBLE_EQ(s.events[3].t_s, 8.0);  // relative: 3 + 5
  EXPECT_EQ(s.events[3].stick_mask, (1u << kPitch) | (1u << kRoll));
  EXPECT_FLOAT_EQ(s.events[3].sticks[kPitch], 0.6f);
  EXPECT_FLOAT_EQ(s.events[3].sticks[kRoll], -0.2f);
  EXPECT_EQ(s.events[5].action, Action::kMode);
  EXPECT_FLOAT_EQ(s.events[5].value, 0.f);
  EXPECT_EQ(s.events[8].index, 6);
  EXPECT_FLOAT_EQ(s.events[9].value, 2.f);
  EXPECT_FLOAT_EQ(s.events[10].value, 0.f);  // until rc_resume
  EXPECT_TRUE(std::isnan(s.events[12].value));  // default altitude
  EXPECT_EQ(s.events[13].action, Action::kLand);
  EXPECT_EQ(s.events[13].line, 16);
  EXPECT_EQ(s.events[15].action, Action::kEnd);
}

TEST(ScenarioParser, MalformedLinesReportTheirLineNumber) {
  const std::pair<std::string, std::string> cases[] = {
      {"t=1 arm\narm\n", "bad.scenario:2: expected 't=<seconds>'"},
      {"\n\nt=abc arm\n", "bad.scenario:3: bad time 'abc'"},
      {"t=nan arm\n", "bad.scenario:1: bad time 'nan'"},
      {"t= arm\n", "bad.scenario:1: bad time ''"},
      {"t=-1 arm\n", "bad.scenario:1: time must not be negative"},
      {"t=5 arm\nt=4 disarm\n", "bad.scenario:2: time 4 s is before the previous event"},
      {"t=1\n", "bad.scenario:1: missing action"},
      {"t=1 jump\n", "bad.scenario:1: unknown action 'jump'"},
      {"t=1 arm now\n", "bad.scenario:1: 'arm' takes no arguments"},
      {"t=1 land please\n", "bad.scenario:1: 'land' takes no arguments"},
      {"t=1 sticks\n", "bad.scenario:1: 'sticks' needs at least one"},
      {"t=1 sticks pitch\n", "bad.scenario:1: expected name=value, got 'pitch'"},
      {"t=1 sticks elevator=0.1\n", "bad.scenario:1: unknown stick 'elevator'"},
      {"t=1 sticks pitch=fast\n", "bad.scenario:1: bad value 'fast' for pitch"},
      {"t=1 sticks pitch=nan\n", "bad.scenario:1: bad value 'nan' for pitch"},
      {"t=1 sticks pitch=inf\n", "bad.scenario:1: bad value 'inf' for pitch"},
      {"t=1 sticks roll=1.2\n", "bad.scenario:1: roll=1.2 outside [-1, 1]"},
      {"t=1 sticks roll=0.1 roll=0.2\n", "bad.scenario:1: roll given twice"},
      {"t=1 mode\n", "bad.scenario:1: 'mode' needs one of"},
      {"t=1 mode acro\n", "bad.scenario:1: unknown mode 'acro'"},
      {"t=1 kill maybe\n", "bad.scenario:1: 'kill' needs on or off"},
      {"t=1 ndt\n", "bad.scenario:1: 'ndt' needs on or off"},
      {"t=1 aux7 1\n", "bad.scenario:1: unknown channel 'aux7'"},
      {"t=1 aux2\n", "bad.scenario:1: 'aux2' needs a value"},
      {"t=1 aux2 3\n", "bad.scenario:1: aux2 3 outside [-1, 1]"},
      {"t=1 takeoff -2\n", "bad.scenario:1: bad takeoff altitude '-2'"},
      {"t=1 takeoff 1 2\n", "bad.scenario:1: 'takeoff' takes at most an altitude"},
      {"t=1 rc_loss 0\n", "bad.scenario:1: bad rc_loss duration '0'"},
      {"t=1 rc_loss 1 2\n", "bad.scenario:1: 'rc_loss' takes at most a duration"},
      {"t=1 end\nt=2 arm\n", "bad.scenario:2: event after 'end'"},
  };
  for (const auto &[text, expected] : cases) {
    const std::string error = parseError(text);
    EXPECT_EQ(error.rfind(expected, 0), 0u) << "got: " << error << "\nexpected prefix: " << expected;
  }
}

TEST(ScenarioParser, MissingFileAndShippedScenariosParse) {
  const omnindt::Expected<Scenario> missing = loadScenario("/nonexistent/x.scenario");
  EXPECT_FALSE(missing);
  EXPECT_NE(missing.error().find("cannot open"), std::string::npos);
  // Every scenario in the repository parses (tests run from the source root).
  int count = 0;
  for (const auto &entry : std::filesystem::directory_iterator("ROMFS/scenarios")) {
    if (entry.path().extension() != ".scenario") continue;
    const omnindt::Expected<Scenario> loaded = loadScenario(entry.path().string());
    EXPECT_TRUE(loaded) << loaded.error();
    ++count;
  }
  EXPECT_GE(count, 3);
}

TEST(ScenarioPlayer, AppliesEventsOnTimeAndEndsRcLoss) {
  const omnindt::Expected<Scenario> parsed =
      parseScenario("t=1 arm\nt=2 sticks pitch=0.5\nt=2 sticks yaw=0.1\nt=3 takeoff 2\n"
                    "t=4 rc_loss 1.5\nt=7 kill on\nt=8 center\nt=9 rc_loss\nt=10 rc_resume\n",
                    "p");
  ASSERT_TRUE(parsed) << parsed.error();
  const Scenario &s = parsed.value();
  ScenarioPlayer p;
  p.load(s, 100.0);  // started at t = 100 s
  RcState st;
  std::vector<CommandRequest> cmds;
  p.advance(100.5, st, cmds);
  EXPECT_EQ(st.arm_switch, 1);
  EXPECT_FLOAT_EQ(st.aux[1], -1.f);  // idle defaults: position mode
  EXPECT_FLOAT_EQ(st.aux[0], -1.f);  // and the NDT switch off, so a first "ndt on" is an edge
  p.advance(101.0, st, cmds);
  EXPECT_EQ(st.arm_switch, 2);
  p.advance(102.0, st, cmds);
  EXPECT_FLOAT_EQ(st.sticks[kPitch], 0.5f);
  EXPECT_FLOAT_EQ(st.sticks[kYaw], 0.1f);  // a later sticks line keeps the others
  EXPECT_TRUE(cmds.empty());
  p.advance(103.0, st, cmds);
  ASSERT_EQ(cmds.size(), 1u);
  EXPECT_EQ(cmds[0].kind, CommandRequest::kTakeoff);
  EXPECT_FLOAT_EQ(cmds[0].altitude, 2.f);
  p.advance(104.0, st, cmds);
  EXPECT_FALSE(st.transmitting);
  p.advance(105.49, st, cmds);
  EXPECT_FALSE(st.transmitting);
  p.advance(105.5, st, cmds);
  EXPECT_TRUE(st.transmitting);
  p.advance(107.0, st, cmds);
  EXPECT_FLOAT_EQ(st.aux[2], 1.f);
  p.advance(108.0, st, cmds);
  EXPECT_FLOAT_EQ(st.sticks[kPitch], 0.f);
  p.advance(109.0, st, cmds);
  EXPECT_FALSE(st.transmitting);
  p.advance(109.9, st, cmds);
  EXPECT_FALSE(st.transmitting);  // no duration: until rc_resume
  p.advance(110.0, st, cmds);
  EXPECT_TRUE(st.transmitting);
  EXPECT_TRUE(p.finished());
}
