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
/// Metadata plus the IR itself (parsed, so it nests as an object).
/// `status_history`: the audited status changes, oldest first.
std::string ProgramShowToJson(const ProgramRecord& program, const std::vector<StatusChange>& history);

}  // namespace virep::storage
