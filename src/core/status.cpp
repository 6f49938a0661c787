// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/status.h"

#include <cstdio>
#include <cstdlib>

namespace vo {

const char* StatusCodeName(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return "OK";
    case StatusCode::kInvalidArgument: return "InvalidArgument";
    case StatusCode::kNotFound: return "NotFound";
    case StatusCode::kFailedPrecondition: return "FailedPrecondition";
    case StatusCode::kOutOfRange: return "OutOfRange";
    case StatusCode::kDataLoss: return "DataLoss";
    case StatusCode::kUnimplemented: return "Unimplemented";
    case StatusCode::kInternal: return "Internal";
  }
  return "Unknown";
}

std::string Status::ToString() const {
  if (ok()) return "OK";
  return std::string(StatusCodeName(code_)) + ": " + message_;
}

Status Status::WithContext(const std::string& context) const {
  if (ok() || context.empty()) return *this;
  return Status(code_, context + ": " + message_);
}

namespace internal {
void CheckFailed(const char* file, int line, const char* expr,
                 const std::string& message) {
  // Programming error inside vo (never user input): report on stderr and stop.
  std::fprintf(stderr, "vo: internal check failed at %s:%d: %s %s\n", file, line,
               expr, message.c_str());
  std::abort();
}
}  // namespace internal

}  // namespace vo
