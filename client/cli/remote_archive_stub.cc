// Built without Fast DDS: `--server` cannot reach a server.
#include <cstdio>

#include "client/cli/archive_cmd.h"

namespace virep::cli {

int RemoteArchive(const std::vector<std::string>&, int) {
  std::fprintf(stderr, "virep: this build has no DDS (Fast DDS was not found): --server is not available\n");
  return 2;
}

}  // namespace virep::cli
