#include "common/base/status.h"

#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "common/base/check.h"

namespace virep {
namespace {
const char* CodeName(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return "OK";
    case StatusCode::kInvalidArgument: return "InvalidArgument";
    case StatusCode::kNotFound: return "NotFound";
    case StatusCode::kIoError: return "IoError";
    case StatusCode::kCorruption: return "Corruption";
    case StatusCode::kUnavailable: return "Unavailable";
    case StatusCode::kResourceExhausted: return "ResourceExhausted";
    case StatusCode::kInternal: return "Internal";
  }
  return "Unknown";
}
}  // namespace

const std::string& Status::message() const {
  static const std::string kEmpty;
  return rep_ ? rep_->message : kEmpty;
}

std::string Status::ToString() const {
  if (ok()) return "OK";
  return std::string(CodeName(rep_->code)) + ": " + rep_->message;
}

Status Status::WithContext(const std::string& context) const {
  if (ok()) return *this;
  return Status(rep_->code, context + ": " + rep_->message);
}

void ThrowBadResultAccess(const Status& status) {
  throw std::logic_error("Result::value() on an error: " + status.ToString());
}

namespace internal {
void ThrowLogicError(const char* condition, const char* file, int line,
                     const std::string& detail) {
  std::string msg = std::string("Failure at ") + file + ":" + std::to_string(line) +
                    ": condition '" + condition + "' failed";
  if (!detail.empty()) msg += ": " + detail;
  throw std::logic_error(msg);
}

void Abort(const char* condition, const char* file, int line) {
  std::fprintf(stderr, "VIREP_DEMAND failed at %s:%d: %s\n", file, line, condition);
  std::abort();
}
}  // namespace internal
}  // namespace virep
