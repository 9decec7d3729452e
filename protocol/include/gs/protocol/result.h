#pragma once
// A value or an error that names the offending field. Used wherever bytes from another
// process are decoded or validated, so that transport callbacks never see an exception.

#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace gs::protocol {

struct Error {
  std::string field;   // dotted path of the offending field, e.g. "camera.fx"
  std::string reason;  // human-readable, says what was expected

  std::string message() const { return field.empty() ? reason : field + ": " + reason; }
};

// Status for checks that produce no value: empty optional = success.
using Status = std::optional<Error>;

template <typename T>
class Result {
 public:
  Result(T value) : v_(std::move(value)) {}      // NOLINT: implicit on purpose
  Result(Error error) : v_(std::move(error)) {}  // NOLINT: implicit on purpose

  bool ok() const { return std::holds_alternative<T>(v_); }
  explicit operator bool() const { return ok(); }

  const T& value() const& { return std::get<T>(v_); }
  T& value() & { return std::get<T>(v_); }
  T&& value() && { return std::get<T>(std::move(v_)); }
  const Error& error() const { return std::get<Error>(v_); }
  // The error alone (empty when ok), e.g. to check a list of results in one loop.
  Status status() const { return ok() ? Status{} : Status{error()}; }

  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }

 private:
  std::variant<T, Error> v_;
};

inline Error makeError(std::string field, std::string reason) {
  return Error{std::move(field), std::move(reason)};
}

}  // namespace gs::protocol
