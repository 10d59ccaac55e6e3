// SQLite implementation of the archive (WAL, foreign keys, prepared statements, versioned
// schema migrations). The only place that includes sqlite3.h is sqlite_store.cc.
#pragma once

#include <memory>
#include <string>

#include "storage/store.h"

namespace virep::storage {

/// Schema version written by this build (PRAGMA user_version). Version history:
///   1: scenes, demonstrations, samples, runs, programs.
///   2: tags, program lineage (parent_id), dlo_frames, artifacts, robots, deliveries, executions.
///   3: program_status_log (the audit of program status changes); runs.undone, runs.rejected.
inline constexpr int kSchemaVersion = 4;

struct SqliteOptions {
  /// How long a locked database is retried before Unavailable (ms).
  int busy_timeout_ms{2000};
  /// Create the file if it does not exist.
  bool create{true};
  /// Mark recordings whose process is gone as interrupted when opening.
  bool recover{true};
  /// Size cap of the database in pages (0: none); writes beyond it fail like a full disk.
  int max_page_count{0};
  /// Set by OpenSqliteStoreReadOnly.
  bool read_only{false};
};

/// Opens (creating or upgrading) an archive at `path` (":memory:" for a private in-memory one).
/// A file that is not SQLite, is corrupt, or has a newer schema is refused with a clear error
/// and left untouched.
Result<std::unique_ptr<Store>> OpenSqliteStore(const std::string& path, const SqliteOptions& options = {});

/// Opens an existing archive for reading only: nothing is written, created or migrated, so an
/// archive on a read-only medium or in a read-only directory can be listed (WAL files that
/// cannot be created: opened as immutable). @returns NotFound when there is no file,
/// InvalidArgument for an older schema (open it for writing once to upgrade).
Result<std::unique_ptr<Store>> OpenSqliteStoreReadOnly(const std::string& path, const SqliteOptions& options = {});

/// SQL of each migration step (index i upgrades from version i to i + 1); exposed for tests
/// that build older databases.
const char* MigrationSql(int from_version);

}  // namespace virep::storage
