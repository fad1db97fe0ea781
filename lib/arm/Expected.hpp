#pragma once

// A minimal std::expected stand-in (C++20 has none): either a value or a human-readable error.
// Used at configuration time (model loading, config validation) so that no exception escapes
// into control code.

#include <optional>
#include <string>
#include <utility>

namespace omnindt::arm {

template <class T>
class Expected {
public:
  Expected(T value) : value_(std::move(value)) {}  // NOLINT: implicit on purpose, like std::expected
  static Expected failure(std::string message) { return Expected(std::move(message), 0); }

  bool ok() const { return value_.has_value(); }
  explicit operator bool() const { return ok(); }
  const T &value() const & { return *value_; }
  T &value() & { return *value_; }
  T &&value() && { return std::move(*value_); }
  const std::string &error() const { return error_; }

private:
  Expected(std::string message, int) : error_(std::move(message)) {}
  std::optional<T> value_;
  std::string error_;
};

}  // namespace omnindt::arm
