// Crash safety of the recorder: a recording process is killed with SIGKILL at random moments,
// many times, into one archive. After each kill the archive passes integrity_check, the killed
// demonstration is marked interrupted on the next open, its committed samples are contiguous
// from 0, and at most one batch (batch period of samples, plus the commit in flight) is lost.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <random>
#include <string>

#include <gtest/gtest.h>

#include "storage/sqlite/sqlite_store.h"
#include "tests/utilities/temp_files.h"

namespace virep::storage {
namespace {

struct Child {
  pid_t pid{-1};
  int out{-1};
};

Child Spawn(const std::string& db) {
  int fds[2];
  if (::pipe(fds) != 0) return {};
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(fds[1], 1);
    ::close(fds[0]);
    ::close(fds[1]);
    ::execl(VIREP_RECORD_STREAM, VIREP_RECORD_STREAM, db.c_str(), "0.05", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  ::close(fds[1]);
  return {pid, fds[0]};
}

// Reads the child's output until `ms` have passed (or, with `until`, as soon as the buffer
// holds it); returns the last count reported.
long ReadFor(int fd, int ms, std::string* buffer, const char* until = nullptr) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  while (std::chrono::steady_clock::now() < end) {
    if (until != nullptr && buffer->find(until) != std::string::npos) break;
    fd_set set;
    FD_ZERO(&set);
    FD_SET(fd, &set);
    timeval tv{0, 5000};
    if (::select(fd + 1, &set, nullptr, nullptr, &tv) > 0) {
      char buf[4096];
      const ssize_t n = ::read(fd, buf, sizeof(buf));
      if (n <= 0) break;
      buffer->append(buf, n);
    }
  }
  long last = 0;
  size_t pos = 0;
  while (pos < buffer->size()) {
    const size_t nl = buffer->find('\n', pos);
    if (nl == std::string::npos) break;
    const std::string line = buffer->substr(pos, nl - pos);
    if (!line.empty() && line[0] != 'd') last = std::stol(line);
    pos = nl + 1;
  }
  return last;
}

GTEST_TEST(CrashTest, SigkillAtRandomMomentsLosesAtMostOneBatch) {
  const std::string db = testing::FreshTempDb("crash");
  std::mt19937 rng(20261213);
  std::uniform_int_distribution<int> delay_ms(60, 400);
  constexpr int kKills = 15;
  constexpr long kMaxLoss = 100;  // 50 ms batch at 1 kHz, plus the batch being committed.
  long worst_loss = 0;
  for (int k = 0; k < kKills; ++k) {
    SCOPED_TRACE(k);
    Child c = Spawn(db);
    ASSERT_GT(c.pid, 0);
    std::string out;
    // The random moment counts from when the demonstration exists (a slow start, e.g. under a
    // sanitizer, must not turn into a kill before it was created).
    ReadFor(c.out, 20000, &out, "demo ");
    ASSERT_NE(out.find("demo "), std::string::npos) << "the recorder did not start";
    const long reported = ReadFor(c.out, delay_ms(rng), &out);
    ::kill(c.pid, SIGKILL);
    int status = 0;
    ::waitpid(c.pid, &status, 0);
    ::close(c.out);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the recorder exited by itself: " << status;

    auto store = OpenSqliteStore(db);  // Recovery runs here.
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    ASSERT_TRUE((*store)->CheckIntegrity().ok());
    const auto demos = (*store)->ListDemonstrations({}).value();
    ASSERT_EQ(demos.size(), static_cast<size_t>(k + 1));
    for (const auto& d : demos) EXPECT_EQ(d.status, DemoStatus::kInterrupted) << d.id;
    const auto rows = (*store)->GetSamples(demos.back().id).value();
    for (size_t i = 0; i < rows.size(); ++i) ASSERT_EQ(rows[i].seq, static_cast<std::int64_t>(i));
    const long loss = reported - static_cast<long>(rows.size());
    worst_loss = std::max(worst_loss, loss);
    EXPECT_LE(loss, kMaxLoss) << "reported " << reported << ", committed " << rows.size();
  }
  std::printf("crash test: %d kills, worst loss %ld samples (limit %ld)\n", kKills, worst_loss, kMaxLoss);
}

}  // namespace
}  // namespace virep::storage
