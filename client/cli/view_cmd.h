// `virep archive view ID`: the review page of a stored demonstration (3D scene, runs,
// transitions, force over time), served on loopback or written as one self-contained file.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

#include "common/base/status.h"
#include "common/teach/pipeline.h"
#include "storage/store.h"

namespace virep::cli {

struct ViewArgs {
  std::string report;  ///< File to write ("-": standard output); empty: serve.
  std::string bind{"127.0.0.1"};
  int port{8341};
  std::string token;
  double seconds{0.0};  ///< Serve this long (0: until SIGINT or SIGTERM).
};

/// Builds the review of demonstration `id` on its stored scene with `params`, then writes or
/// serves it. `remote`: a call through virep-server, which only writes to standard output.
/// Prints the URL (serving) or what it wrote on `out`; returns an exit code.
int ArchiveView(storage::Store& store, std::int64_t id, const teach::PipelineParams& params, const ViewArgs& args,
                bool remote, FILE* out, FILE* err);

}  // namespace virep::cli
