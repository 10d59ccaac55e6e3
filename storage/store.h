// The archive of demonstrations and programs: scenes (content-addressed), demonstrations with
// their samples and runs, program versions with lineage and status. SQLite implementation in
// storage/sqlite/; no SQLite type appears here.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/base/status.h"

namespace virep::storage {

enum class DemoStatus { kRecording, kComplete, kInterrupted };
enum class ProgramStatus { kDraft, kValidated, kApproved, kReleased, kRetired };

const char* ToString(DemoStatus s);
const char* ToString(ProgramStatus s);
std::optional<DemoStatus> ParseDemoStatus(const std::string& s);
std::optional<ProgramStatus> ParseProgramStatus(const std::string& s);

/// One audited program status change.
struct StatusChange {
  ProgramStatus from{ProgramStatus::kDraft};
  ProgramStatus to{ProgramStatus::kDraft};
  std::string actor;
  double at{0.0};  ///< unix seconds
};

/// Whether a program may go from `from` to `to` (the release workflow of
/// reliability-and-security.md §4.3).
bool IsAllowedTransition(ProgramStatus from, ProgramStatus to);

struct SceneRecord {
  std::int64_t id{0};
  std::string name;
  std::string sha256;  ///< Content address (SHA-256 of the canonical scene JSON).
  std::string json;    ///< Canonical scene JSON.
};

/// One recorded sample. Poses are [x, y, z, qw, qx, qy, qz] in the scene's world frame; the
/// wrench is what the DLO exerts on the gripper (N, N·m), world frame.
struct SampleRow {
  std::int64_t seq{0};
  double t{0.0};
  std::array<double, 7> device{0, 0, 0, 1, 0, 0, 0};
  std::array<double, 7> proxy{0, 0, 0, 1, 0, 0, 0};
  std::array<double, 6> wrench{0, 0, 0, 0, 0, 0};
  std::uint32_t buttons{1};  ///< Bit 0: grip.
  std::string state;         ///< Selected contact state ("" when not computed).
};

struct RunRow {
  std::int64_t first{0};
  std::int64_t last{0};
  std::string state;
  bool stable{true};
  std::int64_t undone{0};    ///< Frames of the run the solver undid.
  std::int64_t rejected{0};  ///< Device poses of the run that were held.
};

/// A lower-rate DLO shape (centre-line nodes, world frame, m).
struct DloFrameRow {
  std::int64_t seq{0};
  double t{0.0};
  std::vector<std::array<double, 3>> nodes;
};

/// Generated code of a program version for one target (lineage: program -> code per target).
struct ArtifactRecord {
  std::int64_t id{0};
  std::int64_t program_id{0};
  std::string target;  ///< "urscript", "rapid", "krl", "json", ...
  std::string controller_version;
  std::string skill_lib_version;
  std::string code;
  std::string sha256;
  double created{0.0};  ///< Unix time (s); 0 on AddArtifact: now.
  std::string actor;    ///< Who exported it.
};

/// A simulated execution of a program version (`virep program execute`): lineage.
struct SimulationRecord {
  std::int64_t id{0};
  std::int64_t program_id{0};
  std::string scene_sha256;  ///< The scene it ran on (perturbed: the stored one's).
  std::string perturbation;  ///< "" or "SEED,MM,DEG".
  bool success{false};
  std::string final_state;
  std::string failure;
  std::string report;  ///< The execution report (virep-execution/1 JSON).
  double created{0.0};  ///< 0 on AddSimulation: now.
  std::string actor;
};

struct NewDemonstration {
  std::int64_t scene_id{0};
  std::string operator_name;
  double started{0.0};  ///< Unix time (s).
  std::string parameters{"{}"};  ///< JSON.
  std::string notes;
  std::string source;  ///< Where it came from: "live", an imported file name, ...
  std::vector<std::string> tags;
  DemoStatus status{DemoStatus::kRecording};
};

struct DemoInfo {
  std::int64_t id{0};
  std::int64_t scene_id{0};
  std::string scene_name;
  std::string scene_sha256;
  std::string operator_name;
  double started{0.0};
  std::optional<double> ended;
  DemoStatus status{DemoStatus::kRecording};
  std::string parameters;
  std::string notes;
  std::string source;
  std::vector<std::string> tags;
  std::int64_t num_samples{0};
};

struct DemoFilter {
  std::optional<std::string> scene;  ///< Scene name or sha256 prefix.
  std::optional<std::string> operator_name;
  std::optional<DemoStatus> status;
  std::optional<std::string> tag;
  std::optional<double> since;  ///< started >= since (unix s)
  std::optional<double> until;  ///< started < until
};

struct NewProgram {
  std::int64_t demonstration_id{0};
  std::optional<std::int64_t> parent_id;  ///< The version this one was derived from.
  std::string ir_json;
  std::string generator_version;
  std::string parameters{"{}"};  ///< Analysis parameters (lineage), JSON.
  double created{0.0};
};

struct ProgramRecord {
  std::int64_t id{0};
  std::int64_t demonstration_id{0};
  int version{0};  ///< 1, 2, ... per demonstration.
  ProgramStatus status{ProgramStatus::kDraft};
  std::optional<std::int64_t> parent_id;
  std::string ir_json;
  std::string sha256;
  std::string generator_version;
  std::string parameters;
  double created{0.0};
};

/// Called with (done, total) during long operations.
using Progress = std::function<void(std::int64_t done, std::int64_t total)>;

/// The archive. Errors are Status values: NotFound for unknown ids, InvalidArgument for
/// refused operations (deleting a released program's demonstration), Unavailable for a locked
/// database after the bounded retry, Corruption / IoError from the database.
/// Thread safety: an instance may be used from one thread at a time; the recorder gives its
/// writer thread its own instance.
class Store {
 public:
  virtual ~Store() = default;

  /// Stores a scene once per content hash; returns the id of the (existing or new) row.
  virtual Result<std::int64_t> PutScene(const std::string& name, const std::string& json,
                                        const std::string& sha256) = 0;
  virtual Result<SceneRecord> GetScene(std::int64_t id) = 0;

  virtual Result<std::int64_t> CreateDemonstration(const NewDemonstration& demo) = 0;
  /// Appends samples in one transaction (all or nothing).
  virtual Status AppendSamples(std::int64_t demo, std::span<const SampleRow> samples) = 0;
  virtual Status FinishDemonstration(std::int64_t demo, DemoStatus status, double ended) = 0;
  virtual Result<DemoInfo> GetDemonstration(std::int64_t id) = 0;
  virtual Result<std::vector<DemoInfo>> ListDemonstrations(const DemoFilter& filter) = 0;
  virtual Result<std::vector<SampleRow>> GetSamples(std::int64_t demo, const Progress& progress = {}) = 0;
  /// Replaces the runs of a demonstration.
  virtual Status PutRuns(std::int64_t demo, const std::vector<RunRow>& runs) = 0;
  virtual Result<std::vector<RunRow>> GetRuns(std::int64_t demo) = 0;
  /// Deletes a demonstration with its samples, runs and programs. Refused (InvalidArgument) if
  /// one of its programs is released or was delivered to a robot.
  virtual Status DeleteDemonstration(std::int64_t id) = 0;

  /// Adds the next version of the demonstration's program (status draft).
  virtual Result<std::int64_t> AddProgram(const NewProgram& program) = 0;
  virtual Result<ProgramRecord> GetProgram(std::int64_t id) = 0;
  virtual Result<std::vector<ProgramRecord>> ListPrograms(std::optional<std::int64_t> demo) = 0;
  /// Moves a program one step along draft -> validated -> approved -> released -> retired
  /// (any status but retired may also go straight to retired), with an audit row (who, when,
  /// from, to) in the same transaction. @returns InvalidArgument for any other change
  /// (naming the allowed ones), NotFound for an unknown id.
  virtual Status SetProgramStatus(std::int64_t id, ProgramStatus status, const std::string& actor) = 0;
  /// The audit rows of a program, oldest first.
  virtual Result<std::vector<StatusChange>> GetStatusHistory(std::int64_t program_id) = 0;

  /// DLO shapes recorded at a lower rate than the samples.
  virtual Status AppendDloFrames(std::int64_t demo, std::span<const DloFrameRow> frames) = 0;
  virtual Result<std::vector<DloFrameRow>> GetDloFrames(std::int64_t demo) = 0;

  /// Stores generated code for a program version (sha256 computed here).
  virtual Result<std::int64_t> AddArtifact(const ArtifactRecord& artifact) = 0;
  virtual Result<std::vector<ArtifactRecord>> ListArtifacts(std::int64_t program_id) = 0;
  /// Records a simulated execution of a program version; NotFound for an unknown program.
  virtual Result<std::int64_t> AddSimulation(const SimulationRecord& sim) = 0;
  virtual Result<std::vector<SimulationRecord>> ListSimulations(std::int64_t program_id) = 0;

  /// Marks demonstrations left `recording` by a process that is gone as `interrupted`; returns
  /// how many.
  virtual Result<int> RecoverInterrupted() = 0;
  /// Runs `body` as one transaction: all of its writes land, or (when it returns an error or
  /// the commit fails) none. Store calls inside it are savepoints of it.
  virtual Status InTransaction(const std::function<Status()>& body) = 0;
  /// PRAGMA integrity_check: OK or Corruption with SQLite's report.
  virtual Status CheckIntegrity() = 0;
  /// The schema version of the open database.
  virtual int schema_version() const = 0;
};

}  // namespace virep::storage
