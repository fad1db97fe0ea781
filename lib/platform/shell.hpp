#pragma once
// The image's command shell (PX4's nsh / px4-shell, without the daemon).
//
// Text is split into statements on ';' and newlines; '#' starts a comment; double or single
// quotes group words. Every command returns 0 on success and non-zero on failure; an unknown
// command or bad arguments print usage and return an error, and nothing a user types can
// terminate the process except `shutdown`.

#include <functional>
#include <iosfwd>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "platform/time.hpp"
#include "util/Expected.hpp"

namespace platform {

class Shell;
using Args = std::vector<std::string>;  // args[0] is the command name
using CommandFn = std::function<int(Shell &, const Args &)>;

class Shell {
 public:
  explicit Shell(std::ostream &out);

  // Registers a command; a second registration of the same name replaces the first.
  void add_command(const std::string &name, const std::string &help, CommandFn fn);
  bool has_command(const std::string &name) const;

  // Runs one or more statements. stop_on_error: return at the first failing statement
  // (script and -c mode); otherwise run all and return the first failure code.
  int execute(std::string_view text, bool stop_on_error = true);
  // Runs a script file; `where` prefixes error messages (e.g. "rcS").
  // A script larger than kMaxScriptBytes, a directory, an unreadable file or one already being
  // run (a script that runs itself, directly or through others) is refused.
  int run_file(const std::string &path, bool stop_on_error);
  static constexpr size_t kMaxScriptBytes = 1024 * 1024;
  // Reads statements from `in` until EOF or `shutdown`; prompt printed when interactive.
  int run_interactive(std::istream &in, bool show_prompt);

  std::ostream &out() { return out_; }

  void request_shutdown() { shutdown_ = true; }
  bool shutdown_requested() const { return shutdown_; }
  // While a reason is set, `shutdown` is refused with it (a boot or airframe script that ended
  // the image would silently skip the job). Returns the previous reason, to restore.
  std::string refuse_shutdown(std::string reason) { return std::exchange(shutdown_refusal_, std::move(reason)); }

  // Lets time pass for commands that wait (sleep, listener -n). The image installs a waiter:
  // in lockstep it advances virtual time; on real time it sleeps.
  void set_waiter(std::function<void(hrt_abstime)> waiter) { waiter_ = std::move(waiter); }
  void wait(hrt_abstime duration_us);
  // A command that refreshes until the user asks it to stop (uorb top) polls this. The image
  // installs a check of its terminal; without one (scripts, tests) nobody can interrupt.
  void set_interrupt_check(std::function<bool()> check) { interrupt_check_ = std::move(check); }
  bool can_be_interrupted() const { return static_cast<bool>(interrupt_check_); }
  bool interrupted() { return interrupt_check_ && interrupt_check_(); }
  // Runs `poll` every `step_us` of platform time until it returns true or `timeout_us` passes.
  bool wait_until(const std::function<bool()> &poll, hrt_abstime timeout_us, hrt_abstime step_us = 1000);

  // Splits text into statements of words (exposed for tests). Fails on an unclosed quote.
  static omnindt::Expected<std::vector<Args>> tokenize(std::string_view text);

  // Prints "usage: ..." and returns 1: the common tail of a command's argument check.
  int usage(const std::string &command, const std::string &text);

 private:
  int run_statement(const Args &args);
  void print_help();

  struct Command {
    std::string help;
    CommandFn fn;
  };
  std::ostream &out_;
  std::map<std::string, Command> commands_;
  std::function<void(hrt_abstime)> waiter_;
  std::function<bool()> interrupt_check_;
  bool shutdown_{false};
  std::string shutdown_refusal_;
  int depth_{0};
  std::vector<std::string> running_;  // canonical paths of the scripts being run, outermost first
};

// Parses a number; false unless the whole string is a finite number.
bool parse_double(const std::string &text, double &value);
bool parse_int(const std::string &text, long long &value);
// The same within [min, max]; the failure says what was expected ("'x' is not an integer in
// [0, 7]"). Use these wherever the value is then cast or scaled: nothing wraps or overflows.
omnindt::Expected<long long> parse_int_in(const std::string &text, long long min, long long max);
omnindt::Expected<double> parse_double_in(const std::string &text, double min, double max);

// The whole content of a regular file of at most max_bytes (directories, devices that never
// end, unreadable or larger files are refused with the reason).
omnindt::Expected<std::string> read_text_file(const std::string &path, size_t max_bytes);

}  // namespace platform
