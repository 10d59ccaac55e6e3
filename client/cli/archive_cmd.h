// `virep archive ...` and `virep program ...`: the demonstration and program archive.
#pragma once

#include <string>
#include <vector>

namespace virep::cli {

/// Runs `virep archive <args>`; returns the exit code.
int ArchiveMain(const std::vector<std::string>& args);
/// Runs `virep program <args>` (the same as `virep archive program <args>`).
int ProgramMain(const std::vector<std::string>& args);

}  // namespace virep::cli
