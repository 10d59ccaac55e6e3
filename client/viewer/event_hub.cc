#include "client/viewer/event_hub.h"

namespace virep::viewer {

void EventHub::Publish(const std::string& name, std::string data) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    ++version_;
    Slot* slot = nullptr;
    for (Slot& s : slots_) {
      if (s.name == name) slot = &s;
    }
    if (slot == nullptr) slot = &slots_.emplace_back(Slot{name, {}, 0});
    slot->data = std::move(data);
    slot->version = version_;
  }
  cv_.notify_all();
}

bool EventHub::Next(std::uint64_t* seen, std::vector<Event>* out, std::chrono::milliseconds timeout) {
  out->clear();
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait_for(lock, timeout, [&] { return closed_ || version_ > *seen; });
  if (closed_) return false;
  for (const Slot& s : slots_) {
    if (s.version > *seen) out->emplace_back(s.name, s.data);
  }
  *seen = version_;
  return true;
}

void EventHub::Close() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    closed_ = true;
  }
  cv_.notify_all();
}

}  // namespace virep::viewer
