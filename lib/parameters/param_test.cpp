#include "parameters/param.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "parameters/param_command.hpp"
#include "uorb/Subscription.hpp"
#include "uorb/topics/parameter_update.hpp"

using namespace omnindt;

namespace {
struct Params : ::testing::Test {
  ParamStore &s = ParamStore::instance();
  std::ostringstream out;
  platform::Shell sh{out};
  void SetUp() override {
    s.reset_all();
    register_param_command(sh);
  }
  void TearDown() override { s.reset_all(); }
  int idx(const char *name) { return s.find(name); }
  std::string path(const char *name) { return testing::TempDir() + "/" + name; }
};

class Holder : public ModuleParams {
 public:
  ParamInt<params::SYS_AUTOSTART> autostart{this};
  ParamBool<params::SYS_AUTOCONFIG> autoconfig{this};
};
}  // namespace

TEST_F(Params, FindIsExactAndUnknownIsMinusOne) {
  EXPECT_GE(idx("SYS_AUTOSTART"), 0);
  EXPECT_EQ(idx("SYS_AUTOSTAR"), -1);
  EXPECT_EQ(idx(""), -1);
}

TEST_F(Params, SetChecksTypeAndRange) {
  std::string error;
  EXPECT_TRUE(s.set_from_string(idx("SYS_AUTOSTART"), "4001", error));
  EXPECT_EQ(s.get_int32(idx("SYS_AUTOSTART")), 4001);
  EXPECT_FALSE(s.set_from_string(idx("SYS_AUTOSTART"), "1.5", error));
  EXPECT_NE(error.find("is not an integer"), std::string::npos);
  EXPECT_FALSE(s.set_from_string(idx("SYS_AUTOSTART"), "-1", error));
  EXPECT_NE(error.find("outside [0, 9999999]"), std::string::npos);
  EXPECT_FALSE(s.set_from_string(idx("SYS_AUTOSTART"), "abc", error));
  EXPECT_FALSE(s.set_from_string(idx("SYS_AUTOSTART"), "nan", error));
  EXPECT_FALSE(s.set_from_string(idx("SYS_AUTOCONFIG"), "2", error));
  EXPECT_TRUE(s.set_from_string(idx("SYS_AUTOCONFIG"), "true", error));
  EXPECT_TRUE(s.get_bool(idx("SYS_AUTOCONFIG")));
  EXPECT_EQ(s.get_int32(idx("SYS_AUTOSTART")), 4001);  // refused sets changed nothing
}

TEST_F(Params, ShellCommandsRefuseBadInputWithAClearMessage) {
  EXPECT_EQ(sh.execute("param set NOPE 1"), 1);
  EXPECT_NE(out.str().find("unknown parameter 'NOPE'"), std::string::npos);
  EXPECT_EQ(sh.execute("param set SYS_AUTOSTART 99999999"), 1);
  EXPECT_NE(out.str().find("outside"), std::string::npos);
  EXPECT_EQ(sh.execute("param set SYS_AUTOSTART"), 1);
  EXPECT_EQ(sh.execute("param frob"), 1);
  EXPECT_EQ(sh.execute("param"), 1);
  out.str("");
  EXPECT_EQ(sh.execute("param set SYS_AUTOSTART 12; param show SYS_AUTO*"), 0);
  EXPECT_NE(out.str().find("* SYS_AUTOSTART    [int32] 12"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("2/"), std::string::npos);
}

TEST_F(Params, UpdatesArePublishedAndHandlesRefresh) {
  uORB::Subscription sub{ORB_ID(parameter_update)};
  Holder h;
  EXPECT_EQ(h.autostart.get(), 0);
  std::string error;
  ASSERT_TRUE(s.set(idx("SYS_AUTOSTART"), 7, error));
  parameter_update_s upd{};
  ASSERT_TRUE(sub.update(&upd));
  EXPECT_EQ(upd.changed, 1u);
  EXPECT_EQ(h.autostart.get(), 0);  // handles refresh only on updateParams()
  h.updateParams();
  EXPECT_EQ(h.autostart.get(), 7);
  ASSERT_TRUE(s.set(idx("SYS_AUTOSTART"), 7, error));
  EXPECT_FALSE(sub.updated());  // no change, no update
  EXPECT_TRUE(h.autoconfig.commit(true));
  EXPECT_TRUE(s.get_bool(idx("SYS_AUTOCONFIG")));
}

TEST_F(Params, SetDefaultMovesTheValueUnlessTheUserChangedIt) {
  std::string error;
  ASSERT_TRUE(s.set_default(idx("SYS_AUTOSTART"), 4001, error));
  EXPECT_EQ(s.get_int32(idx("SYS_AUTOSTART")), 4001);
  EXPECT_FALSE(s.is_changed(idx("SYS_AUTOSTART")));
  ASSERT_TRUE(s.set(idx("SYS_AUTOSTART"), 5, error));
  ASSERT_TRUE(s.set_default(idx("SYS_AUTOSTART"), 4002, error));
  EXPECT_EQ(s.get_int32(idx("SYS_AUTOSTART")), 5);
  s.reset(idx("SYS_AUTOSTART"));
  EXPECT_EQ(s.get_int32(idx("SYS_AUTOSTART")), 4002);
}

TEST_F(Params, SaveLoadRoundTripAndTheSaveIsAtomic) {
  std::string error;
  const std::string file = path("params_roundtrip.txt");
  ASSERT_TRUE(s.set(idx("SYS_AUTOSTART"), 4001, error));
  ASSERT_TRUE(s.save(file, error)) << error;
  std::ifstream tmp(file + ".tmp");
  EXPECT_FALSE(tmp.good());  // the temporary was renamed over the target
  s.reset_all();
  ASSERT_TRUE(s.load(file, error)) << error;
  EXPECT_EQ(s.get_int32(idx("SYS_AUTOSTART")), 4001);
  // A save that cannot be written leaves the previous file intact.
  EXPECT_FALSE(s.save("/nonexistent-dir/params.txt", error));
  EXPECT_FALSE(error.empty());
}

TEST_F(Params, CorruptFileIsReportedAndDefaultsStay) {
  std::string error;
  const std::string file = path("params_corrupt.txt");
  ASSERT_TRUE(s.set(idx("SYS_AUTOSTART"), 4001, error));
  ASSERT_TRUE(s.save(file, error));
  s.reset_all();
  {
    std::fstream f(file, std::ios::in | std::ios::out);
    std::string text((std::istreambuf_iterator<char>(f)), {});
    text.replace(text.find("4001"), 4, "4002");  // bit rot: the CRC no longer matches
    f.seekp(0);
    f << text;
  }
  EXPECT_FALSE(s.load(file, error));
  EXPECT_NE(error.find("CRC mismatch"), std::string::npos);
  EXPECT_EQ(s.get_int32(idx("SYS_AUTOSTART")), 0);
  std::ofstream(path("garbage.txt")) << "\x01\x02 not a parameter file";
  EXPECT_FALSE(s.load(path("garbage.txt"), error));
  EXPECT_FALSE(s.load(path("missing.txt"), error));
  EXPECT_EQ(sh.execute("param load " + path("garbage.txt")), 1);
  EXPECT_NE(out.str().find("parameters unchanged"), std::string::npos);
}
