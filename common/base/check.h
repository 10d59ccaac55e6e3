// Precondition checks (throw) and invariant checks (abort), and copy-semantics macros.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace virep::internal {
[[noreturn]] void ThrowLogicError(const char* condition, const char* file, int line,
                                  const std::string& detail);
[[noreturn]] void Abort(const char* condition, const char* file, int line);
}  // namespace virep::internal

/// Caller broke a documented precondition: throws std::logic_error naming the condition.
/// The optional stream expression adds the offending values: VIREP_THROW_UNLESS(n > 0, "n=" << n).
#define VIREP_THROW_UNLESS(cond, ...)                                                   \
  do {                                                                                  \
    if (!(cond)) {                                                                      \
      std::ostringstream virep_detail_;                                                 \
      virep_detail_ << "" __VA_OPT__(<< __VA_ARGS__);                                   \
      ::virep::internal::ThrowLogicError(#cond, __FILE__, __LINE__, virep_detail_.str()); \
    }                                                                                   \
  } while (false)

/// Internal invariant: aborts when false, in every build type.
#define VIREP_DEMAND(cond)                                                      \
  do {                                                                          \
    if (!(cond)) ::virep::internal::Abort(#cond, __FILE__, __LINE__);           \
  } while (false)

#define VIREP_DEFAULT_COPY_AND_MOVE_AND_ASSIGN(T) \
  T(const T&) = default;                          \
  T& operator=(const T&) = default;               \
  T(T&&) = default;                               \
  T& operator=(T&&) = default;

#define VIREP_NO_COPY_NO_MOVE_NO_ASSIGN(T) \
  T(const T&) = delete;                    \
  T& operator=(const T&) = delete;         \
  T(T&&) = delete;                         \
  T& operator=(T&&) = delete;
