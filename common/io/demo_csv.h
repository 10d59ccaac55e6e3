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

/// Writes `t,x,y,z,qw,qx,qy,qz,grip`, every number in its shortest exact form: reading the file
/// back gives the very same doubles, whatever their magnitude.
std::string WriteDemoCsv(const teach::Demonstration& demo);

/// Appends `v` in the shortest form that reads back to exactly `v` (at most 24 bytes).
void AppendCsvNumber(std::string* out, double v);

}  // namespace virep::io
