// The human-readable analysis: the paper's Table 1 (runs), the transitions and the program, as
// `virep analyze` prints it and the server sends it back at the end of a live demonstration.
#pragma once

#include <string>

#include "common/teach/session.h"

namespace virep::io {

std::string AnalysisToText(const teach::AnalysisResult& r);

}  // namespace virep::io
