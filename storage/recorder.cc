#include "storage/recorder.h"

#include <algorithm>
#include <chrono>
#include <cstring>

namespace virep::storage {

namespace {
std::size_t RoundUpPow2(std::size_t n) {
  std::size_t p = 1;
  while (p < n) p <<= 1;
  return p;
}
double Seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}
}  // namespace

void RecordedSample::SetState(const char* s) {
  const std::size_t n = std::strlen(s);
  if (n < sizeof(state)) {
    std::memcpy(state, s, n + 1);
  } else {
    std::memcpy(state, s, sizeof(state) - 2);
    state[sizeof(state) - 2] = '~';
    state[sizeof(state) - 1] = '\0';
  }
}

RecorderStream::RecorderStream(std::int64_t demo, std::size_t capacity)
    : demo_(demo), mask_(RoundUpPow2(capacity) - 1), ring_(mask_ + 1) {}

std::size_t RecorderStream::Size() const {
  return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
}

bool RecorderStream::Push(const RecordedSample& sample) {
  if (failed_.load(std::memory_order_relaxed) || closing_.load(std::memory_order_relaxed)) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  const std::size_t head = head_.load(std::memory_order_relaxed);
  const std::size_t tail = tail_.load(std::memory_order_acquire);
  if (head - tail > mask_) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  ring_[head & mask_] = sample;
  head_.store(head + 1, std::memory_order_release);
  pushed_.fetch_add(1, std::memory_order_relaxed);
  const std::size_t fill = head + 1 - tail;
  if (fill > high_water_.load(std::memory_order_relaxed)) high_water_.store(fill, std::memory_order_relaxed);
  return true;
}

Recorder::Recorder(std::unique_ptr<Store> store, RecorderOptions options)
    : store_(std::move(store)), options_(options) {}

Result<std::unique_ptr<Recorder>> Recorder::Start(std::unique_ptr<Store> store, RecorderOptions options) {
  if (!store) return Status::InvalidArgument("Recorder::Start: no store");
  if (!(options.batch_period > 0) || options.ring_capacity < 2) {
    return Status::InvalidArgument("Recorder::Start: batch_period must be > 0 and ring_capacity >= 2");
  }
  std::unique_ptr<Recorder> r(new Recorder(std::move(store), options));
  r->writer_ = std::thread([p = r.get()] { p->WriterLoop(); });
  return r;
}

Recorder::~Recorder() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  if (writer_.joinable()) writer_.join();
}

Result<RecorderStream*> Recorder::AddStream(std::int64_t demo) {
  std::lock_guard<std::mutex> lock(mu_);
  Result<DemoInfo> info = store_->GetDemonstration(demo);
  if (!info.ok()) return info.status();
  if (info->status != DemoStatus::kRecording) {
    return Status::InvalidArgument("demonstration " + std::to_string(demo) + " is not recording");
  }
  streams_.push_back(std::unique_ptr<RecorderStream>(new RecorderStream(demo, options_.ring_capacity)));
  return streams_.back().get();
}

void Recorder::Drain(RecorderStream* s) {
  if (s->failed()) return;
  const std::size_t head = s->head_.load(std::memory_order_acquire);
  std::size_t tail = s->tail_.load(std::memory_order_relaxed);
  if (head == tail) return;
  // batch_ keeps its elements (and their string capacity) between drains: no allocation in
  // steady state.
  const std::size_t n = head - tail;
  if (batch_.size() < n) batch_.resize(n);
  for (std::size_t k = 0; tail != head; ++tail, ++k) {
    const RecordedSample& r = s->ring_[tail & s->mask_];
    SampleRow& row = batch_[k];
    row.seq = r.seq;
    row.t = r.t;
    std::copy(std::begin(r.device), std::end(r.device), row.device.begin());
    std::copy(std::begin(r.proxy), std::end(r.proxy), row.proxy.begin());
    std::copy(std::begin(r.wrench), std::end(r.wrench), row.wrench.begin());
    row.buttons = r.buttons;
    row.state.assign(r.state);
  }
  // Slots are released only after they were copied; the commit happens outside the ring.
  s->tail_.store(tail, std::memory_order_release);
  const double t0 = Seconds();
  const Status st = store_->AppendSamples(s->demo_, std::span<const SampleRow>(batch_.data(), n));
  const double latency = Seconds() - t0;
  if (!st.ok()) {
    // Disk full or I/O error: stop this recording cleanly; what was committed stays.
    s->error_ = st.ToString();
    s->failed_.store(true, std::memory_order_release);
    return;
  }
  s->committed_ += n;
  ++s->batches_;
  s->latencies_.push_back(latency);
}

void Recorder::WriterLoop() {
  std::unique_lock<std::mutex> lock(mu_);
  bool busy = false;
  while (!stop_) {
    // A stream that filled a quarter of its ring since the last drain is drained again at
    // once: a fast producer then costs commits, not dropped samples.
    if (!busy) {
      cv_.wait_for(lock, std::chrono::duration<double>(options_.batch_period), [this] { return stop_; });
    }
    busy = false;
    for (auto& s : streams_) {
      busy |= s->Size() > (s->mask_ + 1) / 4;
      Drain(s.get());
    }
  }
  for (auto& s : streams_) Drain(s.get());
}

Status Recorder::Finish(RecorderStream* stream, DemoStatus status, double ended, StreamStats* stats) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = std::find_if(streams_.begin(), streams_.end(), [&](const auto& p) { return p.get() == stream; });
  if (it == streams_.end()) return Status::NotFound("Recorder::Finish: unknown stream");
  stream->closing_.store(true, std::memory_order_release);
  Drain(stream);
  const bool failed = stream->failed();
  Status final = store_->FinishDemonstration(stream->demo_, failed ? DemoStatus::kInterrupted : status, ended);
  Status result = failed ? Status::IoError("recording of demonstration " + std::to_string(stream->demo_) +
                                           " stopped: " + stream->error_)
                         : final;
  if (stats) *stats = StatsLocked(stream);
  streams_.erase(it);
  return result;
}

StreamStats Recorder::Stats(const RecorderStream* s) const {
  std::lock_guard<std::mutex> lock(mu_);
  return StatsLocked(s);
}

StreamStats Recorder::StatsLocked(const RecorderStream* s) const {
  StreamStats st;
  st.pushed = s->pushed_.load();
  st.dropped = s->dropped_.load();
  st.committed = s->committed_;
  st.batches = s->batches_;
  st.ring_high_water = s->high_water_.load();
  st.commit_p50 = Percentile(s->latencies_, 0.5);
  st.commit_p99 = Percentile(s->latencies_, 0.99);
  st.commit_max = s->latencies_.empty() ? 0.0 : *std::max_element(s->latencies_.begin(), s->latencies_.end());
  st.failed = s->failed();
  st.error = s->error_;
  return st;
}

}  // namespace virep::storage
