#pragma once
// Ocean current in W (NED): a constant mean plus first-order Gauss-Markov deviations of the
// horizontal speed and direction that revert to the mean,
//   dx/dt = -(x - mean) / T + w,   w white Gaussian,
// sampled with the exact discretisation x_k+1 = mean + (x_k - mean) e^(-dt/T) + sigma sqrt(1 - e^(-2dt/T)) n,
// so `*_stddev` is the stationary standard deviation whatever the step. (Deliberately not the
// relax-to-zero-with-uniform-noise model some simulators use: NOTES.md.) The speed is clipped at 0.
// Direction is the heading the water flows TOWARD, clockwise from north (x), in degrees.
// Seeded: the same seed and steps give the same sequence.
#include <cstdint>
#include <random>

#include <Eigen/Core>

namespace netpen::io {
class YamlNode;
}

namespace netpen::sim {

struct OceanCurrentParams {
  double mean_speed_m_s = 0.0;
  double mean_direction_deg = 0.0;
  double speed_stddev_m_s = 0.0;         // 0 = constant speed
  double speed_time_constant_s = 300.0;
  double direction_stddev_deg = 0.0;     // 0 = constant direction
  double direction_time_constant_s = 600.0;
  double vertical_m_s = 0.0;             // constant NED z component (usually 0)
};

// `current:` map. mean_speed_m_s is required; every other key is optional with the defaults above.
OceanCurrentParams parse_ocean_current_params(const io::YamlNode& node);

class OceanCurrent {
 public:
  // Throws std::invalid_argument on negative stddevs / non-positive time constants.
  OceanCurrent(const OceanCurrentParams& params, std::uint64_t seed);

  // Advances by dt_s (>= 0) and returns the new current velocity in W.
  Eigen::Vector3d step(double dt_s);
  Eigen::Vector3d velocity_W_m_s() const;
  double speed_m_s() const { return speed_ < 0.0 ? 0.0 : speed_; }
  double direction_rad() const { return direction_rad_; }

 private:
  OceanCurrentParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  double speed_;          // GM state (may dip below 0; the output is clipped)
  double direction_rad_;  // GM state
};

}  // namespace netpen::sim
