#pragma once

// The project's one error style: a value or a human-readable reason (a minimal std::expected
// stand-in; C++20 has none). Used wherever something can be refused (files, configurations,
// parameters); Status is the value-less form. No exception escapes into control code.

#include <optional>
#include <string>
#include <utility>

namespace omnindt {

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

/// Success or a reason: `Status::success()`, `Status::failure("why")`, `if (!s) use(s.error())`.
class Status {
public:
  static Status success() { return Status(); }
  static Status failure(std::string message) { return Status(std::move(message)); }
  bool ok() const { return !failed_; }
  explicit operator bool() const { return ok(); }
  const std::string &error() const { return error_; }

private:
  Status() = default;
  explicit Status(std::string message) : error_(std::move(message)), failed_(true) {}
  std::string error_;
  bool failed_{false};
};

}  // namespace omnindt

namespace omnindt::arm {
using omnindt::Expected;
using omnindt::Status;
}  // namespace omnindt::arm
