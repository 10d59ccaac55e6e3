// The 1 kHz recorder: haptic threads push samples into per-stream bounded lock-free rings;
// one writer thread commits them in batches (every batch_period) into the archive.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "common/base/check.h"
#include "storage/store.h"

namespace virep::storage {

/// A sample as the haptic thread records it: fixed size, no allocation. States longer than
/// the buffer are cut (and end in '~'); multi-contact states of up to ~8 contacts fit.
struct RecordedSample {
  std::int64_t seq{0};
  double t{0.0};
  double device[7]{0, 0, 0, 1, 0, 0, 0};
  double proxy[7]{0, 0, 0, 1, 0, 0, 0};
  double wrench[6]{0, 0, 0, 0, 0, 0};
  std::uint32_t buttons{1};
  char state[112]{};
  /// Copies `s` into `state`, cutting it if needed.
  void SetState(const char* s);
};

struct RecorderOptions {
  std::size_t ring_capacity{4096};  ///< Samples per stream (rounded up to a power of two).
  double batch_period{0.05};        ///< s between commits.
};

/// Counters of one stream. Latencies in seconds.
struct StreamStats {
  std::uint64_t pushed{0};
  std::uint64_t dropped{0};  ///< Ring full: the sample was not recorded.
  std::uint64_t committed{0};
  std::uint64_t batches{0};
  std::size_t ring_high_water{0};
  double commit_p50{0.0};
  double commit_p99{0.0};
  double commit_max{0.0};
  bool failed{false};
  std::string error;
};

class Recorder;

/// One recording stream (one demonstration). Push() is for exactly one producer thread.
class RecorderStream {
 public:
  VIREP_NO_COPY_NO_MOVE_NO_ASSIGN(RecorderStream)
  /// Never blocks, never allocates. Returns false if the sample was dropped (ring full, or the
  /// stream failed: see failed()).
  bool Push(const RecordedSample& sample);
  bool failed() const { return failed_.load(std::memory_order_acquire); }
  std::int64_t demonstration() const { return demo_; }

 private:
  friend class Recorder;
  RecorderStream(std::int64_t demo, std::size_t capacity);
  std::size_t Size() const;

  const std::int64_t demo_;
  const std::size_t mask_;
  std::vector<RecordedSample> ring_;
  alignas(64) std::atomic<std::size_t> head_{0};  // Next slot to write (producer).
  alignas(64) std::atomic<std::size_t> tail_{0};  // Next slot to read (writer thread).
  std::atomic<bool> failed_{false};
  std::atomic<bool> closing_{false};
  std::atomic<std::uint64_t> pushed_{0}, dropped_{0};
  std::atomic<std::size_t> high_water_{0};
  // Writer-thread side, guarded by Recorder::mu_.
  std::uint64_t committed_{0}, batches_{0};
  std::vector<double> latencies_;
  std::string error_;
};

/// Owns the writer thread and its own Store connection.
/// Thread safety: AddStream, Finish and Stats may be called from any thread; Push from one
/// producer per stream.
class Recorder {
 public:
  VIREP_NO_COPY_NO_MOVE_NO_ASSIGN(Recorder)
  /// Starts the writer thread on `store` (which it owns from now on).
  static Result<std::unique_ptr<Recorder>> Start(std::unique_ptr<Store> store, RecorderOptions options = {});
  ~Recorder();

  /// Starts recording into demonstration `demo` (status recording). The stream stays valid
  /// until Finish().
  Result<RecorderStream*> AddStream(std::int64_t demo);
  /// Drains and commits the stream, sets the demonstration's final status (complete, or
  /// interrupted if the stream failed) and returns the stream's error, if any.
  /// `stats`, if given, receives the stream's final counters (the stream is gone afterwards).
  Status Finish(RecorderStream* stream, DemoStatus status, double ended, StreamStats* stats = nullptr);
  StreamStats Stats(const RecorderStream* stream) const;

 private:
  Recorder(std::unique_ptr<Store> store, RecorderOptions options);
  void WriterLoop();
  void Drain(RecorderStream* s);  // Requires mu_.
  StreamStats StatsLocked(const RecorderStream* s) const;

  std::unique_ptr<Store> store_;
  RecorderOptions options_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  bool stop_{false};
  std::vector<std::unique_ptr<RecorderStream>> streams_;
  std::vector<SampleRow> batch_;
  std::thread writer_;
};

}  // namespace virep::storage
