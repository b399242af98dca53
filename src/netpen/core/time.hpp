#pragma once
// netpen::Time: an integer count of nanoseconds since the start of a run.
// Every message carries one; floating-point seconds appear only at the edges (logs, configs).
#include <cmath>
#include <cstdint>

namespace netpen {

using Time = std::int64_t;

inline constexpr Time kNanosecondsPerSecond = 1'000'000'000;

inline constexpr double to_seconds(Time t) { return static_cast<double>(t) * 1e-9; }

// Rounds to the nearest nanosecond so that seconds -> Time -> seconds is stable for config values.
inline Time from_seconds(double s) { return static_cast<Time>(std::llround(s * 1e9)); }

// Period of a rate given in Hz, rounded to the nearest nanosecond.
inline Time period_from_hz(double hz) { return from_seconds(1.0 / hz); }

}  // namespace netpen
