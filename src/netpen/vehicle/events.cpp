#include "netpen/vehicle/events.hpp"

#include <algorithm>
#include <cstdio>

namespace netpen::vehicle {

void EventLog::add(Time stamp, std::string kind, std::string detail) {
  std::replace(detail.begin(), detail.end(), '\n', ' ');
  events_.push_back(Event{stamp, std::move(kind), std::move(detail)});
}

std::string EventLog::csv() const {
  std::string out = "t_s,kind,detail\n";
  char buf[32];
  for (const Event& e : events_) {
    std::snprintf(buf, sizeof buf, "%.6f", to_seconds(e.stamp));
    out += buf;
    out += ',';
    out += e.kind;
    out += ",\"";
    for (const char c : e.detail) {
      if (c == '"') out += '"';
      out += c;
    }
    out += "\"\n";
  }
  return out;
}

std::size_t EventLog::count(const std::string& kind) const {
  return static_cast<std::size_t>(std::count_if(events_.begin(), events_.end(), [&](const Event& e) { return e.kind == kind; }));
}

}  // namespace netpen::vehicle
