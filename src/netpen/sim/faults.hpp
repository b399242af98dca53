#pragma once
// Injected faults (docs/faults.md): what goes wrong in the SIMULATED world or in the sensor streams
// the world emits, at given times. The onboard stack is never told: it must discover each fault
// from its data. Pure: parsed specs and queries by time; no fault draws a random number, so a
// schedule needs no seed and a run with faults is as deterministic as one without.
//
// Two sources, one meaning (the contract with `netpen campaign`):
//   CLI:       NAME@START_S[+DURATION_S][,KEY=VALUE]...      (netpen run --fault SPEC, repeatable)
//              e.g. no_tags@20+10, thruster_weak@30,thruster=2,scale=0.5; no +DURATION = to the end
//   scenario:  faults: [{name: no_tags, start_s: 20, duration_s: 10}, {name: thruster_dead,
//              start_s: 30, thruster: 2}, ...]
// Errors: `--fault 'x@': what is wrong` and `file:line: faults[2].start_s: what is wrong`; an
// unknown name lists the known ones.
//
// The faults and their parameters (defaults in brackets; `thruster` is 1..6 in M1..M6 order, `tag`
// an id of the world):
//   no_tags          the renderer draws no tags (the net, walls and light stay)
//   camera_freeze    the last image before the start is re-emitted with new stamps
//   camera_loss      no frames at all
//   imu_dropout      no IMU samples
//   depth_stuck      the last depth value before the start is repeated, with new stamps
//   dvl_loss         no DVL samples
//   thruster_dead    thruster=N: the plant's thrust of thruster N x 0 (its ESC reads 0 rpm)
//   thruster_weak    thruster=N, scale [0.5]: the plant's thrust of thruster N x scale
//   tag_moved        tag=ID, offset_m [0.3]: the true tag slides offset_m along its own x axis (in
//                    its plane; horizontal for a tag on a vertical net); the map keeps the old pose
//   tag_spoof        tag=ID, offset_m [1.0]: a second copy of tag ID is drawn offset_m along its x axis
//   camera_latency   extra_s [0.15]: frames delivered extra_s later, with their capture stamps
//   current_step     speed_m_s [0.3], direction_deg [0: toward +x (north); 90: toward +y]: a
//                    horizontal current added to the world's
//   brownout         scale [0.7]: every thruster's thrust x scale
// Faults of one kind add up: two latencies add, thrust scales multiply, currents add.
#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "netpen/core/msgs.hpp"
#include "netpen/sim/world.hpp"

namespace netpen::io {
class YamlNode;
}

namespace netpen::sim {

enum class FaultKind {
  kNoTags,
  kCameraFreeze,
  kCameraLoss,
  kImuDropout,
  kDepthStuck,
  kDvlLoss,
  kThrusterDead,
  kThrusterWeak,
  kTagMoved,
  kTagSpoof,
  kCameraLatency,
  kCurrentStep,
  kBrownout,
};

const char* fault_name(FaultKind kind);
// Every fault name, in the order above.
std::vector<std::string> fault_names();

struct FaultSpec {
  FaultKind kind = FaultKind::kNoTags;
  std::string spec;    // as given on the command line, or written in that grammar from a scenario entry
  std::string origin;  // where it came from, for messages: "--fault 'SPEC'" or "file:line: faults[2]"
  double start_s = 0.0;
  std::optional<double> duration_s;      // empty: to the end of the run
  std::map<std::string, double> params;  // every parameter of the kind, defaults filled in

  double end_s() const { return duration_s ? start_s + *duration_s : std::numeric_limits<double>::infinity(); }
  bool permanent() const { return !duration_s; }
  // Active on [start_s, end_s).
  bool active(double t_s) const { return t_s >= start_s && t_s < end_s(); }
  double param(const std::string& key) const;
  int int_param(const std::string& key) const { return static_cast<int>(param(key)); }
};

// NAME@START_S[+DURATION_S][,KEY=VALUE]... Throws io::ConfigError "--fault 'TEXT': what is wrong".
FaultSpec parse_fault_spec(const std::string& text);
// One scenario entry {name, start_s, duration_s (optional), parameters...} and the `faults:` list.
// Throw io::ConfigError "file:line: faults[i].key: what is wrong".
FaultSpec parse_fault_entry(const io::YamlNode& node);
std::vector<FaultSpec> parse_fault_list(const io::YamlNode& list);

// A fault's start or end.
struct FaultEvent {
  double t_s = 0.0;
  std::size_t index = 0;  // into FaultSchedule::faults()
  bool start = true;
};

class FaultSchedule {
 public:
  FaultSchedule() = default;
  explicit FaultSchedule(std::vector<FaultSpec> faults);

  // Checks the faults against the true world (tag ids exist). Throws io::ConfigError with the
  // fault's origin.
  void validate(const WorldSpec& world) const;

  const std::vector<FaultSpec>& faults() const { return faults_; }
  bool empty() const { return faults_.empty(); }

  bool active(FaultKind kind, double t_s) const;
  // The sum of the active camera_latency faults' extra_s.
  double extra_camera_latency_s(double t_s) const;
  // Per thruster: the product of the active thruster_dead (0), thruster_weak and brownout scales.
  std::array<double, kThrusterCount> thrust_scale(double t_s) const;
  // The sum of the active current steps, in W (NED), m/s.
  Eigen::Vector3d current_W_m_s(double t_s) const;
  // The faults that change what the camera sees (no_tags, tag_moved, tag_spoof) active at t, as
  // indices: when this changes, the world drawn changes.
  std::vector<std::size_t> world_faults_active(double t_s) const;
  // The world as the camera sees it at t: the true world with the active world faults applied.
  WorldSpec world_at(const WorldSpec& truth, double t_s) const;
  // Starts and ends with t0_s <= t < t1_s, in time order (starts before ends at one instant).
  std::vector<FaultEvent> events_between(double t0_s, double t1_s) const;

 private:
  std::vector<FaultSpec> faults_;
};

// "fault start: no_tags@20+10" / "fault end: ..." (the event text of the run's logs).
std::string fault_event_text(const FaultSchedule& schedule, const FaultEvent& event);

}  // namespace netpen::sim
