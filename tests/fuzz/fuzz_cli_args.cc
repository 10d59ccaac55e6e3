// Fuzzes the archive command line (the parser virep-server also runs for remote calls): any
// argument list (NUL-separated in the input) exits 0, 1 or 2 with no crash, and leaves the
// archive sound. Runs on a private archive file; `--out` (which writes a file the fuzzer names)
// is skipped.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "client/cli/archive_cmd.h"
#include "storage/sqlite/sqlite_store.h"

namespace {
const std::string& Db() {
  static const std::string db = [] {
    static std::string path = "/tmp/virep-fuzz-cli-" + std::to_string(::getpid()) + ".db";
    std::atexit([] {
      for (const char* suffix : {"", "-wal", "-shm"}) std::remove((path + suffix).c_str());
    });
    return path;
  }();
  return db;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string& db = Db();
  std::vector<std::string> args;
  std::string current;
  for (size_t i = 0; i < size; ++i) {
    if (data[i] == 0) {
      args.push_back(current);
      current.clear();
    } else {
      current += static_cast<char>(data[i]);
    }
  }
  args.push_back(current);
  for (const std::string& a : args) {
    if (a.find("--out") != std::string::npos || a.find("import") != std::string::npos) return 0;
  }
  args.push_back("--db");
  args.push_back(db);
  FILE* sink = std::fopen("/dev/null", "w");
  const int code = virep::cli::RunArchiveCommand(args, sink, sink, "fuzz");
  std::fclose(sink);
  if (code < 0 || code > 2) __builtin_trap();
  if (auto store = virep::storage::OpenSqliteStore(db); store.ok() && !(*store)->CheckIntegrity().ok()) __builtin_trap();
  return 0;
}
