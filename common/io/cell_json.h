// Reading a robot-cell description (`virep-cell/1`) for release validation.
#pragma once

#include <string>
#include <string_view>

#include "common/base/status.h"
#include "common/program/validate.h"

namespace virep::io {

/// {"format": "virep-cell/1", "name", "workspace": {"min", "max"}, "base", "reach",
/// "max_speed_contact", "max_speed_free", "max_travel"}; SI, scene frame. Only format and
/// workspace are required. @returns InvalidArgument "<source>: <JSON path>: <what>".
Result<program::CellLimits> CellFromJson(std::string_view text, const std::string& source);

}  // namespace virep::io
