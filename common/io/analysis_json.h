// JSON output of `virep analyze` ("virep-analysis/1") and of the program IR ("virep-program/1").
#pragma once

#include <string>

#include "common/program/program.h"
#include "common/teach/pipeline.h"

namespace virep::io {

/// One-line JSON object of `architecture.md` §4.3; `states` only if `per_sample`.
std::string AnalysisToJson(const teach::AnalysisResult& result, bool per_sample);

/// The program IR as a JSON document (indented when `indent` >= 0).
std::string ProgramToJson(const program::Program& program, int indent = -1);

}  // namespace virep::io

#include "common/teach/simulate.h"

namespace virep::io {

/// JSON of `virep simulate --json` ("virep-simulation/1", architecture.md §4.4).
std::string SimulationToJson(const std::vector<teach::SimFrame>& frames);

}  // namespace virep::io
