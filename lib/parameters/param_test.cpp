#include "parameters/param.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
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
  EXPECT_TRUE(s.set_from_string(idx("SYS_AUTOSTART"), "4001").ok());
  EXPECT_EQ(s.get_int32(idx("SYS_AUTOSTART")), 4001);
  const Status fraction = s.set_from_string(idx("SYS_AUTOSTART"), "1.5");
  EXPECT_FALSE(fraction.ok());
  EXPECT_NE(fraction.error().find("is not an integer"), std::string::npos);
  const Status negative = s.set_from_string(idx("SYS_AUTOSTART"), "-1");
  EXPECT_FALSE(negative.ok());
  EXPECT_NE(negative.error().find("outside [0, 9999999]"), std::string::npos);
  EXPECT_FALSE(s.set_from_string(idx("SYS_AUTOSTART"), "abc").ok());
  EXPECT_FALSE(s.set_from_string(idx("SYS_AUTOSTART"), "nan").ok());
  EXPECT_FALSE(s.set_from_string(idx("SYS_AUTOCONFIG"), "2").ok());
  EXPECT_TRUE(s.set_from_string(idx("SYS_AUTOCONFIG"), "true").ok());
  EXPECT_TRUE(s.get_bool(idx("SYS_AUTOCONFIG")));
  EXPECT_EQ(s.get_int32(idx("SYS_AUTOSTART")), 4001);  // refused sets changed nothing
}

// Found by the param_file fuzzer (`VEH_MOT_MAP int32 11e300` in a file; `param set` reaches it
// too): the message of a refused integer beyond long long cast it to long long (UB, and a wrong
// number in the message). Now the value is reported as given.
TEST_F(Params, AHugeIntegerIsRefusedWithItsOwnValueInTheMessage) {
  const Status huge = s.set(idx("SYS_AUTOSTART"), 1.1e301);
  EXPECT_FALSE(huge.ok());
  EXPECT_NE(huge.error().find("1.1e+301 is outside [0, 9999999]"), std::string::npos) << huge.error();
  const Status hugely_negative = s.set_from_string(idx("SYS_AUTOSTART"), "-1e19");
  EXPECT_FALSE(hugely_negative.ok());
  EXPECT_NE(hugely_negative.error().find("-1e+19 is outside"), std::string::npos) << hugely_negative.error();
  EXPECT_EQ(s.format(idx("SYS_AUTOSTART"), 4100), "4100");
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
  ASSERT_TRUE(s.set(idx("SYS_AUTOSTART"), 7).ok());
  parameter_update_s upd{};
  ASSERT_TRUE(sub.update(&upd));
  EXPECT_EQ(upd.changed, 1u);
  EXPECT_EQ(h.autostart.get(), 0);  // handles refresh only on updateParams()
  h.updateParams();
  EXPECT_EQ(h.autostart.get(), 7);
  ASSERT_TRUE(s.set(idx("SYS_AUTOSTART"), 7).ok());
  EXPECT_FALSE(sub.updated());  // no change, no update
  EXPECT_TRUE(h.autoconfig.commit(true));
  EXPECT_TRUE(s.get_bool(idx("SYS_AUTOCONFIG")));
}

TEST_F(Params, SetDefaultMovesTheValueUnlessTheUserChangedIt) {
  ASSERT_TRUE(s.set_default(idx("SYS_AUTOSTART"), 4001).ok());
  EXPECT_EQ(s.get_int32(idx("SYS_AUTOSTART")), 4001);
  EXPECT_FALSE(s.is_changed(idx("SYS_AUTOSTART")));
  ASSERT_TRUE(s.set(idx("SYS_AUTOSTART"), 5).ok());
  ASSERT_TRUE(s.set_default(idx("SYS_AUTOSTART"), 4002).ok());
  EXPECT_EQ(s.get_int32(idx("SYS_AUTOSTART")), 5);
  s.reset(idx("SYS_AUTOSTART"));
  EXPECT_EQ(s.get_int32(idx("SYS_AUTOSTART")), 4002);
}

TEST_F(Params, SaveLoadRoundTripAndTheSaveIsAtomic) {
  const std::string file = path("params_roundtrip.txt");
  ASSERT_TRUE(s.set(idx("SYS_AUTOSTART"), 4001).ok());
  { const Status saved = s.save(file); ASSERT_TRUE(saved.ok()) << saved.error(); }
  s.reset_all();
  { const Status loaded = s.load(file); ASSERT_TRUE(loaded.ok()) << loaded.error(); }
  EXPECT_EQ(s.get_int32(idx("SYS_AUTOSTART")), 4001);
  // A save that cannot be written says where and why.
  const Status refused = s.save("/nonexistent-dir/params.txt");
  EXPECT_FALSE(refused.ok());
  EXPECT_NE(refused.error().find("/nonexistent-dir/params.txt"), std::string::npos) << refused.error();
}

TEST_F(Params, CorruptFileIsReportedAndDefaultsStay) {
  const std::string file = path("params_corrupt.txt");
  ASSERT_TRUE(s.set(idx("SYS_AUTOSTART"), 4001).ok());
  ASSERT_TRUE(s.save(file).ok());
  s.reset_all();
  {
    std::fstream f(file, std::ios::in | std::ios::out);
    std::string text((std::istreambuf_iterator<char>(f)), {});
    text.replace(text.find("4001"), 4, "4002");  // bit rot: the CRC no longer matches
    f.seekp(0);
    f << text;
  }
  const Status corrupt = s.load(file);
  EXPECT_FALSE(corrupt.ok());
  EXPECT_NE(corrupt.error().find("CRC mismatch"), std::string::npos);
  EXPECT_EQ(s.get_int32(idx("SYS_AUTOSTART")), 0);
  std::ofstream(path("garbage.txt")) << "\x01\x02 not a parameter file";
  EXPECT_FALSE(s.load(path("garbage.txt")).ok());
  EXPECT_FALSE(s.load(path("missing.txt")).ok());
  EXPECT_EQ(sh.execute("param load " + path("garbage.txt")), 1);
  EXPECT_NE(out.str().find("parameters unchanged"), std::string::npos);
}

// A symlink planted where a predictable temporary file would go (another user's trick to make
// `param save` overwrite a file of their choice) is not followed: its target stays as it was.
TEST_F(Params, SaveDoesNotFollowASymlinkPlantedAtTheTemporaryPath) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(path("")) / ("param_symlink_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string file = (dir / "parameters.txt").string();
  const std::string victim = (dir / "victim.txt").string();
  std::ofstream(victim) << "precious\n";
  fs::create_symlink(victim, file + ".tmp");
  ASSERT_TRUE(s.set(idx("SYS_AUTOSTART"), 4001).ok());
  { const Status saved = s.save(file); ASSERT_TRUE(saved.ok()) << saved.error(); }
  std::ifstream in(victim);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_EQ(text, "precious\n");
  EXPECT_FALSE(fs::is_symlink(file));
  s.reset_all();
  { const Status loaded = s.load(file); ASSERT_TRUE(loaded.ok()) << loaded.error(); }
  EXPECT_EQ(s.get_int32(idx("SYS_AUTOSTART")), 4001);
  fs::remove_all(dir);
}

// Two images saving to one file at the same time: every save succeeds, the file is always one
// whole save (its CRC holds) of one of them, and no temporary file is left behind.
TEST_F(Params, ConcurrentSavesFromTwoProcessesAllSucceedAndLeaveOneWholeFile) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(path("")) / ("param_race_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string file = (dir / "parameters.txt").string();
  pid_t children[2];
  for (int c = 0; c < 2; ++c) {
    children[c] = fork();
    ASSERT_GE(children[c], 0);
    if (children[c] == 0) {
      // Different sizes, so that interleaved writes would show in the CRC.
      (void)s.set(idx("SYS_AUTOSTART"), c == 0 ? 4001 : 4100);
      if (c == 1) (void)s.set(idx("SYS_AUTOCONFIG"), 1);
      int failures = 0;
      for (int i = 0; i < 300; ++i) {
        if (!s.save(file).ok()) ++failures;
      }
      _exit(std::min(failures, 100));
    }
  }
  for (pid_t child : children) {
    int status = 0;
    waitpid(child, &status, 0);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0) << "saves that failed in one of the two processes";
  }
  { const Status loaded = s.load(file); ASSERT_TRUE(loaded.ok()) << loaded.error(); }
  const int autostart = s.get_int32(idx("SYS_AUTOSTART"));
  EXPECT_TRUE(autostart == 4001 || autostart == 4100) << autostart;
  size_t entries = 0;
  for (const auto &e : fs::directory_iterator(dir)) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "parameters.txt") << "left behind";
  }
  EXPECT_EQ(entries, 1u);
  fs::remove_all(dir);
}
