// Demonstration CSV (`architecture.md` §4.2): header t,x,y,z,qw,qx,qy,qz [,grip] [,extra...].
#pragma once

#include <string>
#include <string_view>

#include "common/base/status.h"
#include "common/teach/demonstration.h"

namespace virep::io {

/// Parses a demonstration. Lines starting with '#' and blank lines are skipped. Errors name
/// `source`, the line number and the column: empty file, bad header, wrong field count,
/// malformed, NaN or infinite numbers, non-unit quaternions (|norm - 1| > 1e-3), `grip` not
/// 0/1, time not strictly increasing. Columns after the known ones (exported proxy pose,
/// wrench, state) are accepted and ignored.
Result<teach::Demonstration> ParseDemoCsv(std::string_view text, const std::string& source);

/// Reads a demonstration file; its name and SHA-256 go into the result for provenance.
Result<teach::Demonstration> ReadDemoFile(const std::string& path);

/// Writes `t,x,y,z,qw,qx,qy,qz,grip` with enough digits for an exact-enough round trip
/// (1 ns in position, 1e-12 in quaternion components).
std::string WriteDemoCsv(const teach::Demonstration& demo);

}  // namespace virep::io
