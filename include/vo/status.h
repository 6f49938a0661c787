// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// vo::Status and vo::StatusOr<T>: the library's one error policy.
//
// * Bad user input (config, calibration, files, images) returns a non-OK Status
//   whose message says what is wrong and where ("calib.txt:2: P1 has 11 numbers,
//   expected 12").
// * Losing track is not an error: it is data in the per-frame result.
// * Programming errors (violated internal invariants) hit VO_CHECK.
// * Library code never calls exit/abort on user input and never prints.
#pragma once

#include <optional>
#include <string>
#include <type_traits>
#include <utility>

namespace vo {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,   ///< a value breaks a documented rule
  kNotFound,          ///< a file, key or stage name does not exist
  kFailedPrecondition,///< the object is not in a state to do this
  kOutOfRange,        ///< a value is outside its allowed range
  kDataLoss,          ///< a file is truncated or unreadable
  kUnimplemented,     ///< asked for something this build cannot do
  kInternal,          ///< a bug in vo
};

/// Human-readable name of a code ("InvalidArgument").
const char* StatusCodeName(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;  ///< OK
  Status(StatusCode code, std::string message)
      : code_(code), message_(std::move(message)) {}

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  /// "InvalidArgument: <message>" or "OK".
  std::string ToString() const;

  /// Returns a copy whose message is "<context>: <message>" (no-op when OK).
  Status WithContext(const std::string& context) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status OkStatus() { return Status(); }
inline Status InvalidArgumentError(std::string m) {
  return Status(StatusCode::kInvalidArgument, std::move(m));
}
inline Status NotFoundError(std::string m) {
  return Status(StatusCode::kNotFound, std::move(m));
}
inline Status FailedPreconditionError(std::string m) {
  return Status(StatusCode::kFailedPrecondition, std::move(m));
}
inline Status OutOfRangeError(std::string m) {
  return Status(StatusCode::kOutOfRange, std::move(m));
}
inline Status DataLossError(std::string m) {
  return Status(StatusCode::kDataLoss, std::move(m));
}
inline Status UnimplementedError(std::string m) {
  return Status(StatusCode::kUnimplemented, std::move(m));
}
inline Status InternalError(std::string m) {
  return Status(StatusCode::kInternal, std::move(m));
}

/// Either a value or a non-OK Status. Accessing value() of an error is a
/// programming error (VO_CHECK).
template <typename T>
class [[nodiscard]] StatusOr {
 public:
  StatusOr(const Status& status);  // NOLINT: implicit by design
  StatusOr(T value) : value_(std::move(value)) {}  // NOLINT
  /// From a StatusOr of a convertible type, e.g. StatusOr<unique_ptr<Derived>>
  /// to StatusOr<unique_ptr<Base>> (the typed factories' results).
  template <typename U, typename = std::enable_if_t<!std::is_same_v<U, T> &&
                                                    std::is_convertible_v<U&&, T>>>
  StatusOr(StatusOr<U>&& other)  // NOLINT: implicit, as the value is
      : status_(other.status()) {
    if (other.ok()) value_.emplace(std::move(other).value());
  }

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }

  T& value() &;
  const T& value() const&;
  T&& value() &&;
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

 private:
  Status status_;
  std::optional<T> value_;
};

namespace internal {
[[noreturn]] void CheckFailed(const char* file, int line, const char* expr,
                              const std::string& message);
}  // namespace internal

}  // namespace vo

/// Internal invariant check: for programming errors only, never user input.
#define VO_CHECK(cond)                                                \
  do {                                                                \
    if (!(cond)) ::vo::internal::CheckFailed(__FILE__, __LINE__, #cond, ""); \
  } while (0)

#define VO_STATUS_CONCAT_INNER_(a, b) a##b
#define VO_STATUS_CONCAT_(a, b) VO_STATUS_CONCAT_INNER_(a, b)

/// Returns from the enclosing function when `expr` (a Status) is not OK.
#define VO_RETURN_IF_ERROR(expr)                 \
  do {                                           \
    ::vo::Status vo_status_tmp_ = (expr);        \
    if (!vo_status_tmp_.ok()) return vo_status_tmp_; \
  } while (0)

/// `VO_ASSIGN_OR_RETURN(auto x, MakeX());` declares x from a StatusOr or
/// returns its error.
#define VO_ASSIGN_OR_RETURN(lhs, expr) \
  VO_ASSIGN_OR_RETURN_IMPL_(VO_STATUS_CONCAT_(vo_statusor_, __LINE__), lhs, expr)
#define VO_ASSIGN_OR_RETURN_IMPL_(tmp, lhs, expr) \
  auto tmp = (expr);                              \
  if (!tmp.ok()) return tmp.status();             \
  lhs = std::move(tmp).value()

namespace vo {

template <typename T>
StatusOr<T>::StatusOr(const Status& status) : status_(status) {
  if (status_.ok()) {
    status_ = InternalError("StatusOr constructed from an OK Status without a value");
  }
}

template <typename T>
T& StatusOr<T>::value() & {
  if (!ok()) internal::CheckFailed(__FILE__, __LINE__, "ok()", status_.ToString());
  return *value_;
}
template <typename T>
const T& StatusOr<T>::value() const& {
  if (!ok()) internal::CheckFailed(__FILE__, __LINE__, "ok()", status_.ToString());
  return *value_;
}
template <typename T>
T&& StatusOr<T>::value() && {
  if (!ok()) internal::CheckFailed(__FILE__, __LINE__, "ok()", status_.ToString());
  return std::move(*value_);
}

}  // namespace vo
