// The demonstration of the paper's section 5, steps (a)-(f), on deploy/scenes/paper-fig4.json,
// scripted as tip keyframes of the RLO at 1 kHz. Used to generate deploy/demos/paper-fig4.csv
// and by tests that need variations of it.
#pragma once

#include <string>

#include "common/io/scene_io.h"
#include "common/program/program.h"
#include "common/teach/demonstration.h"

namespace virep::testing {

/// The scripted demonstration (no tremor). `rate` in Hz.
teach::Demonstration MakePaperDemo(double rate = 1000.0);

/// Absolute path of a file under the source tree (tests are built with VIREP_SOURCE_DIR).
std::string SourcePath(const std::string& relative);

/// A shipped scene and the program `virep analyze` teaches on it from the shipped paper
/// demonstration (deploy/demos/paper-fig4.csv), computed once per scene file.
struct TaughtPaper {
  io::LoadedScene scene;
  program::Program program;
};
const TaughtPaper& TaughtOn(const std::string& scene_file);

}  // namespace virep::testing
