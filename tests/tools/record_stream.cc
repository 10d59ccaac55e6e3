// Test helper: records a 1 kHz stream into an archive until killed. Prints the number of
// samples pushed so far on stdout (one line per 10 samples, flushed), so a test that kills it
// with SIGKILL knows a lower bound of what it had handed to the recorder.
//   record_stream DB [batch_period_s]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "storage/recorder.h"
#include "storage/sqlite/sqlite_store.h"

int main(int argc, char** argv) {
  using namespace virep::storage;
  if (argc < 2) return 2;
  const double period = argc > 2 ? std::atof(argv[2]) : 0.05;
  auto control = OpenSqliteStore(argv[1]);
  if (!control.ok()) return 1;
  NewDemonstration d;
  d.scene_id = (*control)->PutScene("crash test", "{}", "crash-test-scene").value();
  d.operator_name = "record_stream";
  d.status = DemoStatus::kRecording;
  const auto demo = (*control)->CreateDemonstration(d).value();
  auto recorder = Recorder::Start(OpenSqliteStore(argv[1]).value(), {8192, period}).value();
  RecorderStream* stream = recorder->AddStream(demo).value();
  std::printf("demo %lld\n", static_cast<long long>(demo));
  std::fflush(stdout);
  auto next = std::chrono::steady_clock::now();
  for (std::int64_t seq = 0;; ++seq) {
    RecordedSample s;
    s.seq = seq;
    s.t = seq * 1e-3;
    s.device[0] = 0.001 * seq;
    s.SetState("E/F,7");
    if (!stream->Push(s)) return 3;  // A dropped sample would break the contiguity check.
    if (seq % 10 == 9) {
      std::printf("%lld\n", static_cast<long long>(seq + 1));
      std::fflush(stdout);
    }
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
  }
}
