// Whole-file reading for the io adapters.
#pragma once

#include <string>

#include "common/base/status.h"

namespace virep::io {

/// Reads a whole file. @returns IoError naming the path.
Result<std::string> ReadFile(const std::string& path);

}  // namespace virep::io
