// Whole-file reading for the io adapters.
#pragma once

#include <string>

#include "common/base/status.h"

namespace virep::io {

/// Reads a whole file of at most `max_bytes`, stopping there (a device like /dev/zero or a
/// huge file never fills memory). @returns NotFound (no such file), InvalidArgument (a
/// directory, not readable, larger than max_bytes) or IoError (a read failure), naming the path.
Result<std::string> ReadFile(const std::string& path, size_t max_bytes);

}  // namespace virep::io
