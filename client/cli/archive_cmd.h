// `virep archive ...` and `virep program ...`: the demonstration and program archive, on a
// local file (--db) or through a running virep-server (--server DOMAIN).
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

namespace virep::cli {

/// Runs `virep archive <args>`; returns the exit code. With `--server DOMAIN` the command runs
/// in the server on its archive (RemoteArchive).
int ArchiveMain(const std::vector<std::string>& args);
/// Runs `virep program <args>` (the same as `virep archive program <args>`).
int ProgramMain(const std::vector<std::string>& args);

/// Runs an archive command on a local archive, printing into `out` and `err`; `actor` names
/// who asked in audit rows (empty: this process's user). Commands from several threads run one
/// after the other. Used by the CLI and by virep-server for remote calls and its view.
int RunArchiveCommand(const std::vector<std::string>& args, FILE* out, FILE* err, const std::string& actor);

/// RunArchiveCommand with its output captured (at most `max_output` bytes of it kept).
struct CapturedCommand {
  int exit_code{1};
  std::string output, errors;
};
CapturedCommand RunArchiveCommandCaptured(const std::vector<std::string>& args, const std::string& actor,
                                          size_t max_output);

/// Sends the command to the virep-server on DDS `domain` and prints its output; returns its
/// exit code (1 when no server answers). Defined in remote_archive.cc (with DDS) or as a stub
/// that says this build has no DDS.
int RemoteArchive(const std::vector<std::string>& args, int domain);

}  // namespace virep::cli
