// `virep archive|program ... --server DOMAIN`: the command runs in virep-server on its archive,
// over the archive request/reply topics; its output and exit code come back unchanged.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "client/cli/archive_cmd.h"
#include "proto/dds/bus.h"
#include "proto/gen/Virep.h"

namespace virep::cli {

namespace {
using Clock = std::chrono::steady_clock;
constexpr double kConnectTimeout = 5.0;  // s to find a server
constexpr double kReplyTimeout = 300.0;  // s for a command (a reanalysis of a long demonstration)
constexpr size_t kMaxArgs = 64, kMaxArgLength = 1024;
}  // namespace

int RemoteArchive(const std::vector<std::string>& args, int domain) {
  if (args.size() > kMaxArgs) return std::fprintf(stderr, "virep: at most %zu arguments over --server\n", kMaxArgs), 2;
  for (const auto& a : args) {
    if (a.size() > kMaxArgLength) return std::fprintf(stderr, "virep: an argument is longer than %zu\n", kMaxArgLength), 2;
  }
  proto::BusOptions o;
  o.domain = domain;
  o.participant_name = "virep";
  auto bus = proto::Bus::Create(o);
  if (!bus.ok()) return std::fprintf(stderr, "virep: %s\n", bus.status().message().c_str()), 1;
  auto req = (*bus)->MakeWriter<msg::ArchiveRequest>(proto::Topic::kArchiveRequest);
  auto rep = (*bus)->MakeReader<msg::ArchiveReply>(proto::Topic::kArchiveReply);
  if (!req.ok() || !rep.ok()) return std::fprintf(stderr, "virep: cannot create the archive topics\n"), 1;
  const auto connect = Clock::now() + std::chrono::duration<double>(kConnectTimeout);
  while (Clock::now() < connect && ((*req)->matched() == 0 || (*rep)->counters().matched == 0)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if ((*req)->matched() == 0) {
    std::fprintf(stderr, "virep: no virep-server on DDS domain %d within %.0f s\n", domain, kConnectTimeout);
    return 1;
  }
  msg::ArchiveRequest r;
  // Unique per run: replies are kept for late readers, and a PID can come back.
  const std::string me = "virep-" + std::to_string(::getpid()) + "-" +
                         std::to_string(std::chrono::steady_clock::now().time_since_epoch().count() % 1000000000);
  r.client_id(me);
  r.correlation_id(1);
  for (const auto& a : args) r.args().push_back(a);  // "archive", then the command
  if (!(*req)->Write(r)) return std::fprintf(stderr, "virep: the request could not be sent\n"), 1;
  msg::ArchiveReply reply;
  const auto deadline = Clock::now() + std::chrono::duration<double>(kReplyTimeout);
  while (Clock::now() < deadline) {
    while ((*rep)->Take(&reply)) {
      if (reply.client_id().to_string() != me || reply.correlation_id() != 1) continue;
      std::fwrite(reply.output().data(), 1, reply.output().size(), stdout);
      std::fwrite(reply.errors().data(), 1, reply.errors().size(), stderr);
      return reply.exit_code();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  std::fprintf(stderr, "virep: no reply from virep-server within %.0f s\n", kReplyTimeout);
  return 1;
}

}  // namespace virep::cli
