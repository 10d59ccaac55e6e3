// virep-server: the teaching server (sessions, 1 kHz haptic loops, archive) over DDS.
#include <csignal>

#include <atomic>
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "server/archive_view.h"
#include "server/server.h"

namespace {
std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"virep-server: live teaching sessions over DDS (loopback by default)"};
  virep::server::ServerOptions options;
  std::string log_level = "info";
  app.add_option("--db", options.db, "SQLite archive file (created if missing)")->required();
  app.add_option("--domain", options.bus.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--dds-profile", options.bus.profile_file,
                 "Fast DDS XML file with a participant profile \"virep\" (default: built-in loopback)")
      ->check(CLI::ExistingFile);
  app.add_option("--silence-timeout", options.silence_timeout,
                 "seconds without a pose before a recording is interrupted")
      ->check(CLI::Range(0.005, 10.0));
  app.add_option("--max-demo-seconds", options.max_demo_seconds,
                 "longest demonstration; a full one ends there and is analysed (its trace: 65-113 MB per 1000 s)")
      ->check(CLI::Range(1.0, 7200.0));
  app.add_option("--max-sessions", options.max_sessions, "concurrent sessions")->check(CLI::Range(1, 256));
  app.add_option("--cpu-budget", options.cpu_budget,
                 "cores the sessions' loops may take together, each estimated from its scene when it opens; a session "
                 "beyond it is refused (-1: half the machine's cores, 0: no limit)")
      ->check(CLI::Range(-1.0, 1024.0));
  app.add_option("--spin-sessions", options.spin_sessions,
                 "up to this many sessions poll for their poses (a shorter round trip where a thread wakes slowly, a part "
                 "of a core each); -1: cores - 1, 0: never (the default)")
      ->check(CLI::Range(-1, 256));
  app.add_option("--tick-slice", options.tick_slice_us,
                 "scheduler slice (us) of each session's loop thread, short so that a tick runs soon after its "
                 "wake-up among many threads (Linux >= 6.12; older kernels keep their default); 0: the kernel's default")
      ->check(CLI::Range(static_cast<int>(virep::server::kMinSlice.count()), static_cast<int>(virep::server::kMaxSlice.count())) |
              CLI::Range(0, 0));
  app.add_option("--tick-priority", options.tick_priority,
                 "run each session's loop thread real-time (SCHED_FIFO) at this priority, so a tick preempts every "
                 "other thread (needs CAP_SYS_NICE or an rtprio limit, and a --cpu-budget); 0: normal threads")
      ->check(CLI::Range(virep::server::kMinTickPriority, virep::server::kMaxTickPriority) | CLI::Range(0, 0));
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  virep::viewer::ServeOptions view{"127.0.0.1", -1, ""};
  app.add_option("--view-port", view.port,
                 "serve the archive's 3D review pages on this port (0: any free one; default: none)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--view-bind", view.bind, "address of the review pages (default 127.0.0.1; another one needs --view-token)");
  app.add_option("--view-token", view.token, "token every request to the review pages must carry (at least 16 characters)");
  app.set_config("--config", "", "configuration file (TOML or INI: the long option names)");
  app.allow_config_extras(CLI::config_extras_mode::error);  // An unknown key is a mistake, never ignored.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // Line by line, also into a pipe or a file.
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  spdlog::set_level(spdlog::level::from_str(log_level));
  options.bus.participant_name = "virep-server";
  std::signal(SIGINT, OnSignal);
  std::signal(SIGTERM, OnSignal);
  auto server = virep::server::Server::Start(options);
  if (!server.ok()) {
    spdlog::error("{}", server.status().ToString());
    return server.status().code() == virep::StatusCode::kInvalidArgument ? 2 : 1;
  }
  spdlog::info("virep-server: archive {}, DDS domain {} ({})", options.db, options.bus.domain,
               options.bus.profile_file.empty() ? "loopback" : options.bus.profile_file);
  std::unique_ptr<virep::viewer::ViewServer> review;
  if (view.port >= 0) {
    auto started = virep::server::StartArchiveView(options.db, view);
    if (!started.ok()) {
      spdlog::error("review pages: {}", started.status().message());
      return started.status().code() == virep::StatusCode::kInvalidArgument ? 2 : 1;
    }
    review = *std::move(started);
    std::cout << "virep-server: review pages at " << review->url() << std::endl;
  }
  std::cout << "virep-server ready" << std::endl;  // Scripts wait for this line.
  (*server)->Run(g_stop);
  spdlog::info("virep-server: shutting down");
  if (review) review->Stop();
  server->reset();
  return 0;
}
