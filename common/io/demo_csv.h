// Demonstration CSV (`architecture.md` §4.2): header t,x,y,z,qw,qx,qy,qz [,grip] [,extra...].
#pragma once

#include <memory>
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

/// Reads a demonstration file one sample at a time, in memory bounded by one line (64 KiB): for
/// demonstrations too long to hold. The same rules and messages as ParseDemoCsv.
class DemoCsvReader final : public teach::DemoStream {
 public:
  ~DemoCsvReader() override;
  /// @returns NotFound (no file) or InvalidArgument (not readable), naming the path.
  static Result<std::unique_ptr<DemoCsvReader>> Open(const std::string& path);
  /// The next sample: true, false after the last (the file had a header and samples), or
  /// InvalidArgument naming the line.
  Result<bool> Next(teach::DemoSample* sample) override;
  /// From the beginning again (a second pass).
  Status Rewind() override;
  long line() const override;           ///< Line of the sample Next() gave last.
  std::string sha256() const override;  ///< Of the bytes read so far: the file's, after the last sample.
  const std::string& name() const override;

 private:
  DemoCsvReader();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Reads a demonstration file; its name and SHA-256 go into the result for provenance.
Result<teach::Demonstration> ReadDemoFile(const std::string& path);

/// Writes `t,x,y,z,qw,qx,qy,qz,grip`, every number in its shortest exact form: reading the file
/// back gives the very same doubles, whatever their magnitude.
std::string WriteDemoCsv(const teach::Demonstration& demo);

/// Appends `v` in the shortest form that reads back to exactly `v` (at most 24 bytes).
void AppendCsvNumber(std::string* out, double v);

}  // namespace virep::io
