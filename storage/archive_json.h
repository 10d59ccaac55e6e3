// JSON codec for archive listings (`virep archive ... --json`).
#pragma once

#include <string>
#include <vector>

#include "storage/store.h"

namespace virep::storage {

std::string DemoListToJson(const std::vector<DemoInfo>& demos);
std::string DemoShowToJson(const DemoInfo& demo, const std::vector<RunRow>& runs,
                           const std::vector<ProgramRecord>& programs);
std::string ProgramListToJson(const std::vector<ProgramRecord>& programs);
/// Metadata plus the IR itself (parsed, so it nests as an object); `status_history`: the
/// audited status changes, oldest first; `exports`: the code exported from it (target,
/// controller, library version, sha256, size, when, by whom; not the code itself);
/// `simulations`: its simulated executions (perturbation, outcome, when, by whom).
std::string ProgramShowToJson(const ProgramRecord& program, const std::vector<StatusChange>& history,
                              const std::vector<ArtifactRecord>& artifacts,
                              const std::vector<SimulationRecord>& simulations);

}  // namespace virep::storage
