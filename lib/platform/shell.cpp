#include "platform/shell.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <utility>

#include "platform/romfs.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

namespace platform {

Shell::Shell(std::ostream &out) : out_(out) {
  waiter_ = [](hrt_abstime us) { std::this_thread::sleep_for(std::chrono::microseconds(us)); };
  add_command("help", "list commands", [](Shell &sh, const Args &) {
    sh.print_help();
    return 0;
  });
  add_command("echo", "print the arguments", [](Shell &sh, const Args &args) {
    for (size_t i = 1; i < args.size(); ++i) {
      sh.out() << (i > 1 ? " " : "") << args[i];
    }
    sh.out() << '\n';
    return 0;
  });
  add_command("sleep", "sleep <seconds>: let platform time pass (virtual time in lockstep)",
              [](Shell &sh, const Args &args) {
                double seconds = 0;
                if (args.size() != 2 || !parse_double(args[1], seconds) || seconds < 0 || seconds > 1e6) {
                  return sh.usage("sleep", "sleep <seconds>   (0 .. 1e6)");
                }
                sh.wait(static_cast<hrt_abstime>(seconds * 1e6));
                return 0;
              });
  add_command("source", "source <file>: run a script (a relative name not found here is one of the ROMFS's)",
              [](Shell &sh, const Args &args) {
                if (args.size() != 2) {
                  return sh.usage("source", "source <file>");
                }
                std::error_code ec;
                const bool here = std::filesystem::exists(args[1], ec);
                const bool relative = std::filesystem::path(args[1]).is_relative();
                return sh.run_file(!here && relative ? romfs_path(args[1]) : args[1], true);
              });
  add_command("shutdown", "stop all modules and exit", [](Shell &sh, const Args &) {
    if (!sh.shutdown_refusal_.empty()) {
      sh.out() << "shutdown: refused: " << sh.shutdown_refusal_ << '\n';
      return 1;
    }
    sh.request_shutdown();
    return 0;
  });
}

void Shell::add_command(const std::string &name, const std::string &help, CommandFn fn) {
  commands_[name] = Command{help, std::move(fn)};
}

bool Shell::has_command(const std::string &name) const { return commands_.count(name) != 0; }

void Shell::print_help() {
  // The name column is as wide as the longest name plus two: no name runs into its text.
  size_t width = 0;
  for (const auto &entry : commands_) {
    width = std::max(width, entry.first.size());
  }
  out_ << "commands:\n";
  for (const auto &[name, cmd] : commands_) {
    out_ << "  " << name;
    for (size_t i = name.size(); i < width + 2; ++i) {
      out_ << ' ';
    }
    out_ << cmd.help << '\n';
  }
}

int Shell::usage(const std::string &command, const std::string &text) {
  out_ << command << ": bad arguments\nusage: " << text << '\n';
  return 1;
}

void Shell::wait(hrt_abstime duration_us) {
  if (duration_us > 0) {
    waiter_(duration_us);
  }
}

bool Shell::wait_until(const std::function<bool()> &poll, hrt_abstime timeout_us, hrt_abstime step_us) {
  const hrt_abstime start = hrt_absolute_time();
  while (!poll()) {
    if (hrt_absolute_time() - start >= timeout_us) {
      return false;
    }
    wait(step_us);
  }
  return true;
}

omnindt::Expected<std::vector<Args>> Shell::tokenize(std::string_view text) {
  std::vector<Args> statements;
  Args current;
  std::string word;
  bool in_word = false;
  char quote = 0;
  auto end_word = [&] {
    if (in_word) {
      current.push_back(word);
      word.clear();
      in_word = false;
    }
  };
  auto end_statement = [&] {
    end_word();
    if (!current.empty()) {
      statements.push_back(std::move(current));
      current.clear();
    }
  };
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quote) {
      if (c == quote) {
        quote = 0;
      } else {
        word += c;
      }
      continue;
    }
    if (c == '"' || c == '\'') {
      quote = c;
      in_word = true;
    } else if (c == '#') {
      while (i < text.size() && text[i] != '\n') {
        ++i;
      }
      end_statement();
    } else if (c == ';' || c == '\n') {
      end_statement();
    } else if (c == ' ' || c == '\t' || c == '\r') {
      end_word();
    } else {
      word += c;
      in_word = true;
    }
  }
  if (quote) {
    return omnindt::Expected<std::vector<Args>>::failure(std::string("unclosed quote ") + quote);
  }
  end_statement();
  return statements;
}

int Shell::run_statement(const Args &args) {
  auto it = commands_.find(args[0]);
  if (it == commands_.end()) {
    out_ << args[0] << ": command not found (try 'help')\n";
    return 127;
  }
  // A command must never take the image down: report what escaped and fail the command.
  try {
    return it->second.fn(*this, args);
  } catch (const std::exception &e) {
    out_ << args[0] << ": error: " << e.what() << '\n';
  } catch (...) {
    out_ << args[0] << ": error: unknown exception\n";
  }
  return 1;
}

int Shell::execute(std::string_view text, bool stop_on_error) {
  const omnindt::Expected<std::vector<Args>> statements = tokenize(text);
  if (!statements) {
    out_ << "shell: " << statements.error() << '\n';
    return 2;
  }
  int first_failure = 0;
  for (const Args &args : statements.value()) {
    if (shutdown_) {
      break;
    }
    const int rc = run_statement(args);
    // Module log lines go to stderr unbuffered; flushing here keeps the two in time order when
    // both are piped to one file.
    out_.flush();
    if (rc != 0) {
      if (stop_on_error) {
        return rc;
      }
      if (first_failure == 0) {
        first_failure = rc;
      }
    }
  }
  return first_failure;
}

int Shell::run_file(const std::string &path, bool stop_on_error) {
  if (depth_ > 8) {
    out_ << "source: " << path << ": scripts nested too deep\n";
    return 1;
  }
  // A script that runs itself, directly or through others (`source`, an airframe whose
  // `airframe load` picks itself), is refused: with n such lines it would run n^8 times before
  // the depth limit stopped it, a boot that never ends (found by the boot_script fuzzer).
  std::error_code ec;
  std::string identity = std::filesystem::weakly_canonical(path, ec).string();
  if (ec) identity = path;
  if (std::find(running_.begin(), running_.end(), identity) != running_.end()) {
    out_ << "source: " << path << ": already running (a script cannot run itself)\n";
    return 1;
  }
  const omnindt::Expected<std::string> text = read_text_file(path, kMaxScriptBytes);
  if (!text) {
    out_ << "source: " << text.error() << '\n';
    return 1;
  }
  ++depth_;
  running_.push_back(identity);
  std::istringstream file(text.value());
  std::string line;
  int lineno = 0;
  int first_failure = 0;
  while (!shutdown_ && std::getline(file, line)) {
    ++lineno;
    const int rc = execute(line, true);
    if (rc != 0) {
      out_ << path << ":" << lineno << ": '" << line << "' failed (" << rc << ")\n";
      if (first_failure == 0) {
        first_failure = rc;
      }
      if (stop_on_error) {
        break;
      }
    }
  }
  running_.pop_back();
  --depth_;
  return first_failure;
}

int Shell::run_interactive(std::istream &in, bool show_prompt) {
  std::string line;
  int last = 0;
  while (!shutdown_) {
    if (show_prompt) {
      out_ << "omnindt> " << std::flush;
    }
    if (!std::getline(in, line)) {
      break;
    }
    last = execute(line, true);
  }
  return last;
}

bool parse_double(const std::string &text, double &value) {
  if (text.empty()) {
    return false;
  }
  char *end = nullptr;
  errno = 0;
  const double v = std::strtod(text.c_str(), &end);
  if (errno != 0 || end != text.c_str() + text.size() || !std::isfinite(v)) {
    return false;
  }
  value = v;
  return true;
}

bool parse_int(const std::string &text, long long &value) {
  if (text.empty()) {
    return false;
  }
  char *end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text.c_str(), &end, 0);
  if (errno != 0 || end != text.c_str() + text.size()) {
    return false;
  }
  value = v;
  return true;
}

namespace {
std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}
}  // namespace

omnindt::Expected<long long> parse_int_in(const std::string &text, long long min, long long max) {
  long long v = 0;
  if (!parse_int(text, v) || v < min || v > max) {
    return omnindt::Expected<long long>::failure("'" + text + "' is not an integer in [" + std::to_string(min) + ", " +
                                                 std::to_string(max) + "]");
  }
  return v;
}

omnindt::Expected<double> parse_double_in(const std::string &text, double min, double max) {
  double v = 0;
  if (!parse_double(text, v) || !(v >= min) || !(v <= max)) {
    return omnindt::Expected<double>::failure("'" + text + "' is not a number in [" + number_text(min) + ", " +
                                              number_text(max) + "]");
  }
  return v;
}

omnindt::Expected<std::string> read_text_file(const std::string &path, size_t max_bytes) {
  using Result = omnindt::Expected<std::string>;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return Result::failure(path + ": cannot open");
  if (S_ISDIR(st.st_mode)) return Result::failure(path + ": is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) return Result::failure(path + ": cannot open");
  // Read up to one byte more than allowed: a device that never ends (/dev/zero) stops there. In
  // pieces, so that a small file costs what it holds, not the limit (a buffer of the limit,
  // zeroed, for every script and parameter file was most of what the fuzz targets measured).
  std::string text;
  std::array<char, 64 * 1024> piece;
  while (text.size() <= max_bytes) {
    const size_t want = std::min(piece.size(), max_bytes + 1 - text.size());
    in.read(piece.data(), static_cast<std::streamsize>(want));
    const auto got = static_cast<size_t>(in.gcount());
    if (got == 0) break;
    text.append(piece.data(), got);
  }
  if (text.size() > max_bytes) {
    return Result::failure(path + ": larger than " + std::to_string(max_bytes / 1024) + " KiB");
  }
  if (in.bad()) return Result::failure(path + ": read error");
  return text;
}

}  // namespace platform
