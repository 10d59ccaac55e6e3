// Real processes for end-to-end tests: spawn with output to a file, wait for a line, signal,
// wait with a timeout. Every process is killed when its handle goes away.
#pragma once

#include <signal.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace virep::testing {

class Process {
 public:
  Process(const std::vector<std::string>& argv, const std::string& log) : log_(log) {
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    if (posix_spawn(&pid_, args[0], &fa, nullptr, args.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Process() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      int st;
      ::waitpid(pid_, &st, 0);
    }
  }
  bool started() const { return pid_ > 0; }
  std::string Output() const {
    std::ifstream in(log_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  /// Waits until the output contains `text`; false on timeout or exit.
  bool WaitFor(const std::string& text, double seconds) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < deadline) {
      if (Output().find(text) != std::string::npos) return true;
      if (Poll()) return Output().find(text) != std::string::npos;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  void Signal(int sig) {
    if (pid_ > 0 && !exited_) ::kill(pid_, sig);
  }
  /// Exit code (-1 killed by a signal, -2 timeout).
  int Wait(double seconds) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < deadline) {
      if (Poll()) return code_;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -2;
  }
  pid_t pid() const { return pid_; }

 private:
  bool Poll() {
    if (exited_) return true;
    if (pid_ <= 0) {  // Never started (waitpid(-1) would reap another child, or "succeed").
      exited_ = true;
      code_ = 127;
      return true;
    }
    int st = 0;
    if (::waitpid(pid_, &st, WNOHANG) != pid_) return false;
    exited_ = true;
    code_ = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    return true;
  }
  std::string log_;
  pid_t pid_{-1};
  bool exited_{false};
  int code_{-1};
};

/// Timing bounds hold for optimised builds; a sanitizer build runs 2-3x slower, and CI sets
/// VIREP_TIMING_SLACK (a factor) for it.
inline double TimingSlack() {
  const char* s = std::getenv("VIREP_TIMING_SLACK");
  return s ? std::max(1.0, std::atof(s)) : 1.0;
}

/// A sanitizer build's teaching step costs about ten times an optimised build's (a 20-segment
/// cable: 0.95 cores estimated under ASan), so the server's default CPU budget would refuse the
/// second session of a test that is not about admission: under VIREP_TIMING_SLACK, a server
/// started without an explicit --cpu-budget gets none.
inline void AddSanitizerBudget(std::vector<std::string>* argv) {
  if (TimingSlack() == 1.0 || std::find(argv->begin(), argv->end(), "--cpu-budget") != argv->end()) return;
  argv->push_back("--cpu-budget");
  argv->push_back("0");
}

}  // namespace virep::testing
