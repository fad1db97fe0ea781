#include "platform/shell.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "platform/module.hpp"

using namespace platform;

TEST(Shell, TokenizesStatementsQuotesAndComments) {
  const omnindt::Expected<std::vector<Args>> tokenized =
      Shell::tokenize("param set A 1; echo \"a b\" 'c;d' # comment; ignored\nsleep 2");
  ASSERT_TRUE(tokenized.ok()) << tokenized.error();
  const std::vector<Args> &st = tokenized.value();
  ASSERT_EQ(st.size(), 3u);
  EXPECT_EQ(st[0], (Args{"param", "set", "A", "1"}));
  EXPECT_EQ(st[1], (Args{"echo", "a b", "c;d"}));
  EXPECT_EQ(st[2], (Args{"sleep", "2"}));
  const omnindt::Expected<std::vector<Args>> unclosed = Shell::tokenize("echo \"open");
  EXPECT_FALSE(unclosed.ok());
  EXPECT_NE(unclosed.error().find("unclosed"), std::string::npos);
}

TEST(Shell, UnknownCommandFailsAndSaysSo) {
  std::ostringstream out;
  Shell sh(out);
  EXPECT_EQ(sh.execute("frobnicate now"), 127);
  EXPECT_NE(out.str().find("frobnicate: command not found"), std::string::npos);
}

TEST(Shell, BadArgumentsPrintUsage) {
  std::ostringstream out;
  Shell sh(out);
  EXPECT_EQ(sh.execute("sleep"), 1);
  EXPECT_EQ(sh.execute("sleep banana"), 1);
  EXPECT_EQ(sh.execute("sleep -1"), 1);
  EXPECT_NE(out.str().find("usage: sleep <seconds>"), std::string::npos);
}

TEST(Shell, ScriptModeStopsAtFirstFailureAndReportsTheLine) {
  std::ostringstream out;
  Shell sh(out);
  int ran = 0;
  sh.add_command("count", "", [&](Shell &, const Args &) { return ++ran, 0; });
  EXPECT_NE(sh.execute("count; nope; count", true), 0);
  EXPECT_EQ(ran, 1);
  EXPECT_NE(sh.execute("count; nope; count", false), 0);
  EXPECT_EQ(ran, 3);

  const std::string path = testing::TempDir() + "/script.sh";
  std::ofstream(path) << "count\n# a comment\n\nbroken_command\ncount\n";
  EXPECT_EQ(sh.run_file(path, true), 127);
  EXPECT_EQ(ran, 4);
  EXPECT_NE(out.str().find(path + ":4: 'broken_command' failed"), std::string::npos);
  EXPECT_EQ(sh.run_file("/nonexistent/file", true), 1);
}

TEST(Shell, ExceptionInACommandIsReportedNotFatal) {
  std::ostringstream out;
  Shell sh(out);
  sh.add_command("throws", "", [](Shell &, const Args &) -> int { throw std::runtime_error("boom"); });
  EXPECT_EQ(sh.execute("throws"), 1);
  EXPECT_NE(out.str().find("throws: error: boom"), std::string::npos);
}

TEST(Shell, ShutdownStopsTheRestOfTheInput) {
  std::ostringstream out;
  Shell sh(out);
  std::istringstream in("echo one\nshutdown\necho two\n");
  sh.run_interactive(in, false);
  EXPECT_TRUE(sh.shutdown_requested());
  EXPECT_EQ(out.str(), "one\n");
}

TEST(Shell, SleepUsesTheInstalledWaiter) {
  std::ostringstream out;
  Shell sh(out);
  hrt_abstime waited = 0;
  sh.set_waiter([&](hrt_abstime us) { waited += us; });
  EXPECT_EQ(sh.execute("sleep 2.5"), 0);
  EXPECT_EQ(waited, 2500000u);
}

namespace {
class DummyModule : public ModuleBase {
 public:
  static std::unique_ptr<DummyModule> create(Shell &, const Args &args, std::string &error) {
    if (args.size() > 2 && args[2] == "--fail") {
      error = "asked to fail";
      return nullptr;
    }
    return std::make_unique<DummyModule>();
  }
  void print_status(std::ostream &out) const override { out << "dummy ok\n"; }
  int custom_command(Shell &sh, const Args &args) override {
    if (args[1] == "poke") {
      sh.out() << "poked\n";
      return 0;
    }
    return -1;
  }
};
}  // namespace

TEST(ModuleRegistry, StartStopStatusAndCustomCommands) {
  std::ostringstream out;
  Shell sh(out);
  ModuleRegistry reg;
  reg.add(sh, make_module_info<DummyModule>("dummy", "a test module", "  poke     say poked\n"));
  EXPECT_EQ(sh.execute("dummy status"), 1);  // not running
  EXPECT_EQ(sh.execute("dummy start --fail"), 1);
  EXPECT_NE(out.str().find("start failed: asked to fail"), std::string::npos);
  EXPECT_EQ(sh.execute("dummy start"), 0);
  EXPECT_EQ(sh.execute("dummy start"), 1);  // already running
  EXPECT_EQ(sh.execute("dummy status"), 0);
  EXPECT_NE(out.str().find("dummy: dummy ok"), std::string::npos);
  EXPECT_EQ(sh.execute("dummy poke"), 0);
  EXPECT_EQ(sh.execute("dummy wobble"), 1);
  EXPECT_NE(out.str().find("unknown command 'wobble'"), std::string::npos);
  EXPECT_EQ(sh.execute("dummy"), 1);  // usage
  EXPECT_EQ(sh.execute("dummy stop"), 0);
  EXPECT_EQ(sh.execute("dummy stop"), 1);
  EXPECT_FALSE(reg.is_running("dummy"));
}

TEST(Shell, HelpKeepsEveryNameApartFromItsDescription) {
  std::ostringstream out;
  Shell sh(out);
  sh.add_command("a_command_name_of_twenty_five", "what it does", [](Shell &, const Args &) { return 0; });
  ASSERT_EQ(sh.execute("help"), 0);
  EXPECT_NE(out.str().find("  a_command_name_of_twenty_five  what it does\n"), std::string::npos) << out.str();
  // Shorter names line their descriptions up in the same column.
  EXPECT_NE(out.str().find("  help                           list commands\n"), std::string::npos) << out.str();
}

// Numbers that are then cast or scaled are checked against their range: nothing wraps
// (4294967296 is not rotor 0) and nothing overflows a later cast (1e300 seconds).
TEST(Shell, RangedParsersRefuseWhatWouldWrapOrOverflow) {
  EXPECT_EQ(parse_int_in("7", 0, 7).value(), 7);
  EXPECT_EQ(parse_int_in("0x10", 0, 100).value(), 16);
  for (const char *bad : {"4294967296", "4294971396", "-1", "8", "99999999999999999999", "1.5", "", "7 "}) {
    const auto v = parse_int_in(bad, 0, 7);
    ASSERT_FALSE(v.ok()) << bad;
    EXPECT_NE(v.error().find("[0, 7]"), std::string::npos) << v.error();
  }
  EXPECT_DOUBLE_EQ(parse_double_in("2.5", 0, 1e6).value(), 2.5);
  for (const char *bad : {"1e300", "-1", "nan", "inf", "1e309", "x"}) {
    const auto v = parse_double_in(bad, 0, 1e6);
    ASSERT_FALSE(v.ok()) << bad;
    EXPECT_NE(v.error().find("not a number in [0, 1e+06]"), std::string::npos) << v.error();
  }
}

// A script is a regular file of bounded size: a directory is not an empty script, and an
// endless device (/dev/zero) is refused after the limit instead of filling memory.
TEST(Shell, ScriptsThatAreDirectoriesOrEndlessAreRefused) {
  std::ostringstream out;
  Shell sh(out);
  EXPECT_EQ(sh.execute("source /tmp"), 1);
  EXPECT_NE(out.str().find("/tmp: is a directory"), std::string::npos) << out.str();
  EXPECT_EQ(sh.execute("source /dev/zero"), 1);
  EXPECT_NE(out.str().find("/dev/zero: larger than 1024 KiB"), std::string::npos) << out.str();
  const auto text = read_text_file("/dev/zero", 4096);
  ASSERT_FALSE(text.ok());
  const std::string path = testing::TempDir() + "/shell_small_script";
  std::ofstream(path) << "echo from the file\n";
  out.str("");
  EXPECT_EQ(sh.execute("source " + path), 0);
  EXPECT_EQ(out.str(), "from the file\n");
  EXPECT_EQ(read_text_file(path, 19).value(), "echo from the file\n");
  EXPECT_FALSE(read_text_file(path, 18).ok());
  std::remove(path.c_str());
}

// Found by the boot_script fuzzer: an airframe whose `airframe load` picked itself, on a few lines,
// ran 5^9 times before the depth limit ended each branch (a boot that never ends). A script that
// runs itself, directly or through another, is refused; running one script twice in a row is not.
TEST(Shell, AScriptThatRunsItselfIsRefusedNotRunExponentially) {
  std::ostringstream out;
  Shell sh(out);
  const std::string a = testing::TempDir() + "/shell_self_a";
  const std::string b = testing::TempDir() + "/shell_self_b";
  std::ofstream(a) << "echo in a\nsource " << a << "\nsource " << b << "\n";
  std::ofstream(b) << "echo in b\nsource " << a << "\n";
  EXPECT_NE(sh.run_file(a, false), 0);
  const std::string text = out.str();
  auto count = [&](const std::string &what) {
    size_t n = 0;
    for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("in a\n"), 1u) << text;
  EXPECT_EQ(count("in b\n"), 1u) << text;
  EXPECT_EQ(count("already running (a script cannot run itself)"), 2u) << text;
  out.str("");
  EXPECT_EQ(sh.execute("source " + b + "; echo between; source " + b), 1) << "b sources a, which sources b: refused";
  std::ofstream(b) << "echo only b\n";
  out.str("");
  EXPECT_EQ(sh.execute("source " + b + "; source " + b), 0) << out.str();
  EXPECT_EQ(out.str(), "only b\nonly b\n");
  std::remove(a.c_str());
  std::remove(b.c_str());
}

// While a script must not end the image (rcS, an airframe), `shutdown` fails with the reason;
// the reason is restored afterwards, so that a later `shutdown` works.
TEST(Shell, ShutdownCanBeRefusedWithAReason) {
  std::ostringstream out;
  Shell sh(out);
  const std::string previous = sh.refuse_shutdown("an airframe file cannot end the image");
  EXPECT_EQ(sh.execute("shutdown"), 1);
  EXPECT_FALSE(sh.shutdown_requested());
  EXPECT_NE(out.str().find("shutdown: refused: an airframe file cannot end the image"), std::string::npos) << out.str();
  sh.refuse_shutdown(previous);
  EXPECT_EQ(sh.execute("shutdown"), 0);
  EXPECT_TRUE(sh.shutdown_requested());
}
