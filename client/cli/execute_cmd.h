// `virep execute`: the on-line phase in simulation (common/exec) and the robustness study.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>

namespace virep::cli {

struct ExecuteArgs {
  std::string scene, program, demo, perturb;
  int study{0};
  std::uint64_t seed{1};
  bool json{false}, allow_scene_mismatch{false};
};

/// Adds `execute` to `app`; returns the subcommand.
CLI::App* AddExecuteCommand(CLI::App* app, ExecuteArgs* args);

/// Exit codes: 0 the program reached its final state (a study: it ran), 1 it did not (the
/// report says where), 2 bad input.
int Execute(const ExecuteArgs& args);

}  // namespace virep::cli
