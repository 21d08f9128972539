#include "server/runtime/hub.h"

namespace youbot::server {

void Hub::PushEvent(v1::ServerEvent event) {
  std::lock_guard lock(events_mu_);
  events_.emplace_back(++event_seq_, std::move(event));
  while (events_.size() > kMaxEvents) events_.pop_front();
}

std::vector<v1::ServerEvent> Hub::EventsSince(uint64_t after, uint64_t* last) const {
  std::lock_guard lock(events_mu_);
  std::vector<v1::ServerEvent> out;
  for (const auto& [seq, ev] : events_)
    if (seq > after) out.push_back(ev);
  *last = event_seq_;
  return out;
}

uint64_t Hub::event_seq() const {
  std::lock_guard lock(events_mu_);
  return event_seq_;
}

void Hub::Close() {
  closed_.store(true);
  state.WakeAll();
  status.WakeAll();
  map.WakeAll();
  poses.WakeAll();
  scene.WakeAll();
}

}  // namespace youbot::server
