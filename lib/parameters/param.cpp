#include "parameters/param.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "platform/shell.hpp"
#include "uorb/Publication.hpp"
#include "uorb/topics/parameter_update.hpp"

namespace omnindt {
namespace {

const char *type_name(ParamType t) {
  switch (t) {
    case ParamType::Int32:
      return "int32";
    case ParamType::Float:
      return "float";
    case ParamType::Bool:
      return "bool";
  }
  return "?";
}

uint32_t crc32(const std::string &data) {
  uint32_t crc = 0xFFFFFFFFu;
  for (unsigned char c : data) {
    crc ^= c;
    for (int k = 0; k < 8; ++k) {
      crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
  }
  return ~crc;
}

constexpr const char *kHeader = "# omnindt parameters v1";

}  // namespace

ParamStore &ParamStore::instance() {
  static ParamStore store;
  return store;
}

ParamStore::ParamStore() {
  for (size_t i = 0; i < kParamCount; ++i) {
    defaults_[i] = param_info(i).default_value;
    values_[i].store(encode(param_info(i).type, defaults_[i]));
  }
}

uint32_t ParamStore::encode(ParamType type, double value) {
  switch (type) {
    case ParamType::Float:
      return std::bit_cast<uint32_t>(static_cast<float>(value));
    case ParamType::Int32:
      return static_cast<uint32_t>(static_cast<int32_t>(value));
    case ParamType::Bool:
      return value != 0.0 ? 1u : 0u;
  }
  return 0;
}

int ParamStore::find(std::string_view name) const {
  // The table is sorted by name: binary search.
  size_t lo = 0, hi = kParamCount;
  while (lo < hi) {
    const size_t mid = (lo + hi) / 2;
    const int c = name.compare(param_info(mid).name);
    if (c == 0) return static_cast<int>(mid);
    if (c < 0) {
      hi = mid;
    } else {
      lo = mid + 1;
    }
  }
  return -1;
}

double ParamStore::get(int index) const {
  switch (info(index).type) {
    case ParamType::Float:
      return static_cast<double>(get_float(index));
    case ParamType::Int32:
      return get_int32(index);
    case ParamType::Bool:
      return get_bool(index) ? 1.0 : 0.0;
  }
  return 0.0;
}

double ParamStore::default_value(int index) const {
  std::lock_guard lock(write_mutex_);
  return defaults_[index];
}

bool ParamStore::is_changed(int index) const {
  std::lock_guard lock(write_mutex_);
  return values_[index].load() != encode(info(index).type, defaults_[index]);
}

Status ParamStore::check(int index, double value) const {
  const ParamInfo &p = info(index);
  if (!std::isfinite(value)) {
    return Status::failure(std::string(p.name) + ": value must be finite");
  }
  if (p.type != ParamType::Float && value != std::floor(value)) {
    return Status::failure(std::string(p.name) + " is " + type_name(p.type) + ": " + format(index, value) +
                           " is not an integer");
  }
  // Floats are stored as float: compare what will be stored, so that a default like 0.1 passes.
  const double stored = p.type == ParamType::Float ? static_cast<double>(static_cast<float>(value)) : value;
  const double lo = p.type == ParamType::Float ? static_cast<double>(static_cast<float>(p.min)) : p.min;
  const double hi = p.type == ParamType::Float ? static_cast<double>(static_cast<float>(p.max)) : p.max;
  if (stored < lo || stored > hi) {
    return Status::failure(std::string(p.name) + ": " + format(index, value) + " is outside [" +
                           format(index, p.min) + ", " + format(index, p.max) + "]" +
                           (p.unit[0] ? std::string(" ") + p.unit : std::string()));
  }
  return Status::success();
}

void ParamStore::store(int index, double value) { values_[index].store(encode(info(index).type, value)); }

void ParamStore::notify() {
  static uORB::Publication<parameter_update_s> pub{ORB_ID(parameter_update)};
  parameter_update_s msg{};
  msg.timestamp = hrt_absolute_time();
  msg.instance = update_count_.fetch_add(1) + 1;
  uint32_t changed = 0;
  for (size_t i = 0; i < kParamCount; ++i) {
    if (values_[i].load() != encode(param_info(i).type, defaults_[i])) ++changed;
  }
  msg.changed = changed;
  msg.custom_default = custom_default_;
  pub.publish(msg);
}

Status ParamStore::set(int index, double value) {
  if (index < 0 || static_cast<size_t>(index) >= kParamCount) {
    return Status::failure("no such parameter");
  }
  if (Status checked = check(index, value); !checked) {
    return checked;
  }
  std::lock_guard lock(write_mutex_);
  const uint32_t before = values_[index].load();
  store(index, value);
  if (values_[index].load() != before) {
    notify();
  }
  return Status::success();
}

Status ParamStore::set_from_string(int index, const std::string &text) {
  const ParamInfo &p = info(index);
  double value = 0;
  if (p.type == ParamType::Bool && (text == "true" || text == "false")) {
    value = text == "true" ? 1.0 : 0.0;
  } else if (!platform::parse_double(text, value)) {
    return Status::failure(std::string(p.name) + " is " + type_name(p.type) + ": '" + text + "' is not a number");
  }
  if (p.type == ParamType::Bool && value != 0.0 && value != 1.0) {
    return Status::failure(std::string(p.name) + " is bool: use 0, 1, true or false");
  }
  return set(index, value);
}

Status ParamStore::set_default(int index, double value) {
  if (Status checked = check(index, value); !checked) {
    return checked;
  }
  std::lock_guard lock(write_mutex_);
  const bool was_default = values_[index].load() == encode(info(index).type, defaults_[index]);
  defaults_[index] = value;
  custom_default_ = true;
  if (was_default) {
    store(index, value);
  }
  notify();
  return Status::success();
}

void ParamStore::reset(int index) {
  std::lock_guard lock(write_mutex_);
  store(index, defaults_[index]);
  notify();
}

void ParamStore::reset_all() {
  std::lock_guard lock(write_mutex_);
  for (size_t i = 0; i < kParamCount; ++i) {
    defaults_[i] = param_info(i).default_value;
    store(static_cast<int>(i), defaults_[i]);
  }
  custom_default_ = false;
  notify();
}

std::string ParamStore::format(int index, double value) const {
  const ParamInfo &p = info(index);
  char buf[64];
  if (p.type == ParamType::Float) {
    std::snprintf(buf, sizeof(buf), "%.9g", value);
  } else if (value > -9.2e18 && value < 9.2e18) {
    std::snprintf(buf, sizeof(buf), "%lld", static_cast<long long>(value));
  } else {
    // Beyond long long (a refused 1e300 being reported): the cast would be undefined (UBSan,
    // found by the param_file fuzzer); print the number as given.
    std::snprintf(buf, sizeof(buf), "%.9g", value);
  }
  return buf;
}

Status ParamStore::save(const std::string &path) const {
  std::string body = std::string(kHeader) + "\n";
  for (size_t i = 0; i < kParamCount; ++i) {
    const int idx = static_cast<int>(i);
    if (is_changed(idx)) {
      body += std::string(param_info(i).name) + " " + type_name(param_info(i).type) + " " + format(idx, get(idx)) + "\n";
    }
  }
  char trailer[32];
  std::snprintf(trailer, sizeof(trailer), "# crc32 %08x\n", crc32(body));
  body += trailer;

  // A temporary name of our own, created exclusively (mkstemp: O_CREAT | O_EXCL): a symlink
  // planted at a predictable name is never followed, and two images saving at once never write
  // into one file. The rename then replaces the file whole.
  std::string tmp = path + ".XXXXXX";
  const int fd = ::mkostemp(tmp.data(), O_CLOEXEC);
  if (fd < 0) return Status::failure(path + ": cannot create a temporary file beside it: " + std::strerror(errno));
  auto fail = [&](const std::string &what) {
    const int err = errno;
    ::unlink(tmp.c_str());
    return Status::failure(what + ": " + std::strerror(err));
  };
  if (::fchmod(fd, 0644) != 0) {
    ::close(fd);
    return fail(tmp);
  }
  size_t written = 0;
  while (written < body.size()) {
    const ssize_t n = ::write(fd, body.data() + written, body.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const Status failed = fail(tmp);
      ::close(fd);
      return failed;
    }
    written += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const Status failed = fail(tmp);
    ::close(fd);
    return failed;
  }
  if (::close(fd) != 0) return fail(tmp);
  if (::rename(tmp.c_str(), path.c_str()) != 0) return fail(path);
  // Make the rename itself durable.
  const size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash + 1);
  if (const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
  return Status::success();
}

Status ParamStore::load(const std::string &path, std::vector<std::string> *warnings) {
  const Expected<std::string> read = platform::read_text_file(path, 1024 * 1024);
  if (!read) {
    return Status::failure(read.error());
  }
  const std::string &text = read.value();
  // Check the whole file before applying anything.
  const size_t trailer = text.rfind("# crc32 ");
  if (text.rfind(kHeader, 0) != 0 || trailer == std::string::npos) {
    return Status::failure(path + ": not an omnindt parameter file (header or CRC line missing)");
  }
  unsigned int expected = 0;
  if (std::sscanf(text.c_str() + trailer, "# crc32 %8x", &expected) != 1 ||
      crc32(text.substr(0, trailer)) != expected) {
    return Status::failure(path + ": CRC mismatch, file is corrupt");
  }
  struct Entry {
    int index;
    double value;
  };
  std::vector<Entry> entries;
  std::istringstream lines(text.substr(0, trailer));
  std::string line;
  int lineno = 0;
  while (std::getline(lines, line)) {
    ++lineno;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string name, type, value;
    if (!(fields >> name >> type >> value)) {
      return Status::failure(path + ":" + std::to_string(lineno) + ": malformed line");
    }
    const int idx = find(name);
    double v = 0;
    if (idx < 0) {
      if (warnings) warnings->push_back(name + ": unknown parameter, skipped");
      continue;
    }
    if (type != type_name(info(idx).type) || !platform::parse_double(value, v)) {
      if (warnings) warnings->push_back(name + ": type or value mismatch, skipped");
      continue;
    }
    if (const Status checked = check(idx, v); !checked) {
      if (warnings) warnings->push_back(name + ": " + checked.error() + ", skipped");
      continue;
    }
    entries.push_back({idx, v});
  }
  std::lock_guard lock(write_mutex_);
  for (const Entry &e : entries) {
    store(e.index, e.value);
  }
  notify();
  return Status::success();
}

void ModuleParams::updateParams() {
  for (ParamHandleBase *h : handles_) {
    h->update();
  }
}

}  // namespace omnindt
