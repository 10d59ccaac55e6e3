// Reading the skill-program IR back (`virep-program/1`, written by io::ProgramToJson): for
// program export, execution and the archive. Strict: every key known, every type checked, the
// IR's invariants validated; an error names the JSON path of the fault.
#pragma once

#include <string>
#include <string_view>

#include "common/base/status.h"
#include "common/program/program.h"

namespace virep::io {

/// @returns InvalidArgument "<source>: <JSON path>: <what>" for malformed JSON, an unknown or
///          missing key, a wrong type, or a program that fails program::ValidateProgram.
Result<program::Program> ProgramFromJson(std::string_view text, const std::string& source);

}  // namespace virep::io
