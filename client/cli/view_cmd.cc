#include "client/cli/view_cmd.h"

#include <signal.h>

#include <cerrno>
#include <cmath>
#include <ctime>

#include "client/cli/cli_common.h"
#include "client/viewer/http_view.h"
#include "client/viewer/page.h"
#include "common/io/review_json.h"
#include "common/io/scene_io.h"
#include "common/teach/review.h"
#include "storage/archive.h"

namespace virep::cli {

namespace {

Result<std::string> ReviewPageOf(storage::Store& store, std::int64_t id, const teach::PipelineParams& params) {
  Result<storage::DemoInfo> info = store.GetDemonstration(id);
  if (!info.ok()) return info.status();
  Result<storage::SceneRecord> record = store.GetScene(info->scene_id);
  if (!record.ok()) return record.status();
  Result<io::LoadedScene> scene = io::ParseScene(record->json, "archive scene " + std::to_string(info->scene_id));
  if (!scene.ok()) return scene.status();
  Result<teach::Demonstration> demo = storage::LoadDemonstration(store, id);
  if (!demo.ok()) return demo.status();
  if (demo->samples.empty()) return Status::InvalidArgument("demonstration " + std::to_string(id) + " has no samples");
  Result<teach::Review> review = teach::BuildReview(scene->scene, scene->sha256, *demo, params);
  if (!review.ok()) return review.status();
  const std::string title = "demonstration " + std::to_string(id) + (info->source.empty() ? "" : " (" + info->source + ")");
  return viewer::ViewPage(io::ReviewToJson(scene->scene, *review, {scene->sha256, title}));
}

// Blocks SIGINT and SIGTERM (before the server's thread starts, so it inherits the mask) and
// waits for one, or for `seconds` when positive.
class SignalWait {
 public:
  SignalWait() {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set_, &old_);
  }
  ~SignalWait() { pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
  void Wait(double seconds) {
    if (seconds <= 0.0) {
      int sig = 0;
      sigwait(&set_, &sig);
      return;
    }
    timespec ts{static_cast<time_t>(seconds), static_cast<long>(std::fmod(seconds, 1.0) * 1e9)};
    while (sigtimedwait(&set_, nullptr, &ts) < 0 && errno == EINTR) {
    }
  }

 private:
  sigset_t set_, old_;
};

int Serve(const std::string& page, const ViewArgs& args, FILE* out, FILE* err) {
  SignalWait signals;
  auto server = viewer::ViewServer::Start({args.bind, args.port, args.token}, page);
  if (!server.ok()) {
    std::fprintf(err, "virep: %s\n", server.status().message().c_str());
    return ExitCode(server.status());
  }
  std::fprintf(out, "view: %s\n", (*server)->url().c_str());
  std::fflush(out);
  signals.Wait(args.seconds);
  (*server)->Stop();
  return kOk;
}

}  // namespace

int ArchiveView(storage::Store& store, std::int64_t id, const teach::PipelineParams& params, const ViewArgs& args,
                bool remote, FILE* out, FILE* err) {
  if (remote && args.report != "-") {
    std::fprintf(err, "virep: through a server, archive view only writes the page to standard output (--report -)\n");
    return kUsage;
  }
  Result<std::string> page = ReviewPageOf(store, id, params);
  if (!page.ok()) {
    std::fprintf(err, "virep: %s\n", Printable(page.status().message(), 2000).c_str());
    return ExitCode(page.status());
  }
  if (args.report == "-") {
    std::fwrite(page->data(), 1, page->size(), out);
    return kOk;
  }
  if (!args.report.empty()) {
    if (Status s = WriteTextFile(args.report, *page); !s.ok()) {
      std::fprintf(err, "virep: %s\n", s.message().c_str());
      return ExitCode(s);
    }
    std::fprintf(out, "wrote the review page of demonstration %lld to %s\n", static_cast<long long>(id),
                 Printable(args.report).c_str());
    return kOk;
  }
  return Serve(*page, args, out, err);
}

}  // namespace virep::cli
