// `virep execute`: the on-line phase in simulation (common/exec) and the robustness study.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/exec/executor.h"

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

/// SEED,MM,DEG (shift up to MM millimetres, turn up to DEG degrees); empty: nullopt.
Result<std::optional<exec::Perturbation>> ParsePerturbation(const std::string& text);

/// The report of one execution (virep-execution/1 JSON, indented).
std::string ExecutionReportJson(const exec::ExecResult& r, const std::optional<exec::Perturbation>& p,
                                const std::vector<std::string>& warnings);
/// The report as a table (stdout).
void PrintExecutionTable(const exec::ExecResult& r);

}  // namespace virep::cli
