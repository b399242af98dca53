#pragma once
// vehicle::EventLog: the runtime's timeline (link, commands, failsafes), one row per event, in the
// order they happened. `netpen vehicle` writes it as OUT/events.csv.
#include <string>
#include <vector>

#include "netpen/core/time.hpp"

namespace netpen::vehicle {

struct Event {
  Time stamp = 0;      // companion clock (ns)
  std::string kind;    // e.g. "failsafe_hold", "command_accepted", "vehicle_heartbeat_lost"
  std::string detail;  // free text, no newline
};

class EventLog {
 public:
  void add(Time stamp, std::string kind, std::string detail = {});
  const std::vector<Event>& events() const { return events_; }
  // "t_s,kind,detail\n" then one row per event (detail quoted, quotes doubled).
  std::string csv() const;
  std::size_t count(const std::string& kind) const;

 private:
  std::vector<Event> events_;
};

}  // namespace netpen::vehicle
