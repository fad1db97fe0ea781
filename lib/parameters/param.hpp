#pragma once
// The run-time parameter store and typed handles (PX4's param API, in C++).
//
// Values live in a table generated from every module.yaml. Reads are lock-free (one atomic word
// per parameter); writes are checked against the declared type and range, serialised, and
// announced on `parameter_update`. Modules keep typed handles (ParamFloat<params::X>) inside a
// ModuleParams and call updateParams() when parameter_update arrives.
// Files are text, one `NAME type value` line per changed parameter, a CRC-32 trailer, written
// atomically (temp file, fsync, rename, fsync of the directory); a corrupt file changes nothing.

#include <atomic>
#include <bit>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "parameters/param_table.hpp"
#include "util/Expected.hpp"

namespace omnindt {

class ParamStore {
 public:
  static ParamStore &instance();

  // Index of a parameter by name, or -1.
  int find(std::string_view name) const;
  const ParamInfo &info(int index) const { return param_info(static_cast<size_t>(index)); }

  float get_float(int index) const { return std::bit_cast<float>(values_[index].load(std::memory_order_acquire)); }
  int32_t get_int32(int index) const {
    return static_cast<int32_t>(values_[index].load(std::memory_order_acquire));
  }
  bool get_bool(int index) const { return values_[index].load(std::memory_order_acquire) != 0; }
  // The value as a double, whatever the type.
  double get(int index) const;
  bool is_changed(int index) const;  // differs from the (airframe) default
  double default_value(int index) const;

  // Sets a value; refused with a reason if it is not finite, not an integer for int32/bool, or
  // out of [min, max]. Publishes parameter_update when the value changed.
  Status set(int index, double value);
  // Parses text for the parameter's type ("1.5", "3", "true"), then set().
  Status set_from_string(int index, const std::string &text);
  // Changes the default (airframe files): the value follows unless the user changed it.
  Status set_default(int index, double value);
  void reset(int index);
  void reset_all();
  // reset_all() plus the update counter back to zero, as after a boot. Tests only.
  void reset_for_tests() {
    update_count_.store(0);
    reset_all();
  }

  // Writes the changed parameters to `path` atomically (a private temporary file, fsync, rename):
  // the file is always one whole save, whoever else saves to it at the same time.
  Status save(const std::string &path) const;
  // Applies a saved file. A file that fails its checks (header, syntax, CRC) changes nothing.
  // Lines naming unknown parameters or out-of-range values are skipped and reported in `warnings`.
  Status load(const std::string &path, std::vector<std::string> *warnings = nullptr);

  const std::string &default_file() const { return default_file_; }
  void set_default_file(std::string path) { default_file_ = std::move(path); }

  uint32_t update_count() const { return update_count_.load(); }
  // Formats a value with the parameter's type and decimals.
  std::string format(int index, double value) const;

 private:
  ParamStore();
  Status check(int index, double value) const;
  void store(int index, double value);
  void notify();
  static uint32_t encode(ParamType type, double value);

  std::atomic<uint32_t> values_[kParamCount > 0 ? kParamCount : 1];
  double defaults_[kParamCount > 0 ? kParamCount : 1];
  bool custom_default_{false};
  mutable std::mutex write_mutex_;
  std::atomic<uint32_t> update_count_{0};
  std::string default_file_{"parameters.txt"};
};

// A group of parameter handles refreshed together; modules derive from it (PX4's ModuleParams).
class ParamHandleBase;
class ModuleParams {
 public:
  ModuleParams() = default;
  virtual ~ModuleParams() = default;
  ModuleParams(const ModuleParams &) = delete;
  ModuleParams &operator=(const ModuleParams &) = delete;
  // Reloads every handle, then calls the module's hook.
  virtual void updateParams();
  void add_handle(ParamHandleBase *h) { handles_.push_back(h); }

 private:
  std::vector<ParamHandleBase *> handles_;
};

class ParamHandleBase {
 public:
  virtual ~ParamHandleBase() = default;
  virtual void update() = 0;
};

template <params P>
class Param : public ParamHandleBase {
 public:
  static constexpr ParamType kType = param_type(P);
  using value_type = std::conditional_t<kType == ParamType::Float, float,
                                        std::conditional_t<kType == ParamType::Int32, int32_t, bool>>;

  explicit Param(ModuleParams *owner) {
    if (owner) owner->add_handle(this);
    update();
  }
  void update() override {
    const ParamStore &s = ParamStore::instance();
    if constexpr (kType == ParamType::Float) {
      value_ = s.get_float(kIndex);
    } else if constexpr (kType == ParamType::Int32) {
      value_ = s.get_int32(kIndex);
    } else {
      value_ = s.get_bool(kIndex);
    }
  }
  value_type get() const { return value_; }
  // Writes to the store (and so to every other handle at their next update).
  bool commit(value_type v) {
    if (!ParamStore::instance().set(kIndex, static_cast<double>(v))) return false;
    value_ = v;
    return true;
  }
  static constexpr int index() { return kIndex; }

 private:
  static constexpr int kIndex = static_cast<int>(P);
  value_type value_{};
};

// The type in the handle's name must match the declaration in module.yaml (checked at compile
// time), so a float parameter cannot be read through an int handle.
template <params P>
class ParamFloat final : public Param<P> {
  static_assert(param_type(P) == ParamType::Float, "parameter is not declared as float");

 public:
  using Param<P>::Param;
};
template <params P>
class ParamInt final : public Param<P> {
  static_assert(param_type(P) == ParamType::Int32, "parameter is not declared as int32");

 public:
  using Param<P>::Param;
};
template <params P>
class ParamBool final : public Param<P> {
  static_assert(param_type(P) == ParamType::Bool, "parameter is not declared as bool");

 public:
  using Param<P>::Param;
};

}  // namespace omnindt
