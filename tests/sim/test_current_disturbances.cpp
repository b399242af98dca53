#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "netpen/core/angles.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/sim/disturbances.hpp"
#include "netpen/sim/ocean_current.hpp"

namespace netpen::sim {
namespace {

TEST(OceanCurrent, ConstantWithoutNoise) {
  OceanCurrentParams p;
  p.mean_speed_m_s = 0.2;
  p.mean_direction_deg = 90.0;  // flowing east
  OceanCurrent c(p, 1);
  for (int i = 0; i < 10; ++i) c.step(0.1);
  EXPECT_NEAR(c.velocity_W_m_s().x(), 0.0, 1e-12);
  EXPECT_NEAR(c.velocity_W_m_s().y(), 0.2, 1e-12);
}

TEST(OceanCurrent, GaussMarkovRevertsToTheMeanWithTheConfiguredStatistics) {
  OceanCurrentParams p;
  p.mean_speed_m_s = 0.12;
  p.speed_stddev_m_s = 0.03;
  p.speed_time_constant_s = 20.0;
  p.mean_direction_deg = 30.0;
  p.direction_stddev_deg = 10.0;
  p.direction_time_constant_s = 40.0;
  OceanCurrent c(p, 42);
  const double dt = 1.0;
  const int n = 200000;
  std::vector<double> s(n), d(n);
  for (int i = 0; i < n; ++i) {
    c.step(dt);
    s[i] = c.speed_m_s();
    d[i] = c.direction_rad();
  }
  auto mean = [](const std::vector<double>& x) {
    double m = 0;
    for (double v : x) m += v;
    return m / x.size();
  };
  auto autocorr = [&](const std::vector<double>& x, int lag) {
    const double m = mean(x);
    double num = 0, den = 0;
    for (std::size_t i = 0; i + lag < x.size(); ++i) num += (x[i] - m) * (x[i + lag] - m);
    for (double v : x) den += (v - m) * (v - m);
    return num / den;
  };
  double var = 0;
  const double ms = mean(s);
  for (double v : s) var += (v - ms) * (v - ms);
  EXPECT_NEAR(ms, 0.12, 0.003);
  EXPECT_NEAR(std::sqrt(var / n), 0.03, 0.002);
  EXPECT_NEAR(mean(d), deg_to_rad(30.0), deg_to_rad(1.5));
  // First-order Gauss-Markov: autocorrelation exp(-lag / T).
  EXPECT_NEAR(autocorr(s, 20), std::exp(-1.0), 0.05);
  EXPECT_NEAR(autocorr(d, 40), std::exp(-1.0), 0.06);
}

TEST(OceanCurrent, SeededAndDeterministic) {
  OceanCurrentParams p;
  p.mean_speed_m_s = 0.1;
  p.speed_stddev_m_s = 0.05;
  p.direction_stddev_deg = 20;
  OceanCurrent a(p, 7), b(p, 7), c(p, 8);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d va = a.step(0.5), vb = b.step(0.5), vc = c.step(0.5);
    EXPECT_EQ(va, vb);
    differs = differs || (va - vc).norm() > 1e-9;
    EXPECT_GE(a.speed_m_s(), 0.0);
  }
  EXPECT_TRUE(differs);
}

TEST(OceanCurrent, ParsesAndValidates) {
  auto n = io::YamlNode::parse_string("mean_speed_m_s: 0.1\nspeed_stddev_m_s: 0.02\nmean_direction_deg: 45\n", "c.yaml");
  const auto p = parse_ocean_current_params(n);
  EXPECT_DOUBLE_EQ(p.speed_stddev_m_s, 0.02);
  EXPECT_THROW(parse_ocean_current_params(io::YamlNode::parse_string("mean_speed_m_s: -1\n", "c.yaml")), io::ConfigError);
  EXPECT_THROW(parse_ocean_current_params(io::YamlNode::parse_string("mean_speed_m_s: 0.1\nspeed: 2\n", "c.yaml")),
               io::ConfigError);
  EXPECT_THROW(parse_ocean_current_params(io::YamlNode::parse_string("mean_speed_m_s: .nan\n", "c.yaml")), io::ConfigError);
}

TEST(Disturbances, TetherForceStatisticsAndMoment) {
  DisturbanceParams p;
  p.tether.enabled = true;
  p.tether.mean_force_W_N = {-2.0, 1.0};
  p.tether.stddev_N = 0.5;
  p.tether.time_constant_s = 10.0;
  p.tether.attach_B_m = {-0.2, 0.0, -0.1};
  Disturbances d(p, 3);
  double sx = 0, sxx = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    d.step(1.0);
    const double fx = d.tether_force_W_N().x();
    sx += fx;
    sxx += fx * fx;
  }
  const double m = sx / n;
  EXPECT_NEAR(m, -2.0, 0.05);
  EXPECT_NEAR(std::sqrt(sxx / n - m * m), 0.5, 0.03);
  EXPECT_EQ(d.tether_force_W_N().z(), 0.0);
  // The wrench is the force in B and r x f about the origin.
  const Eigen::Matrix3d R = rotation_from_rpy(0.0, 0.0, 0.5);
  const Vector6d w = d.tether_wrench_B(R);
  const Eigen::Vector3d fB = R.transpose() * d.tether_force_W_N();
  EXPECT_TRUE(w.head<3>().isApprox(fB, 1e-12));
  EXPECT_TRUE(w.tail<3>().isApprox(p.tether.attach_B_m.cross(fB), 1e-12));
}

TEST(Disturbances, SloshIsASinusoid) {
  DisturbanceParams p;
  p.slosh.enabled = true;
  p.slosh.amplitude_m_s = 0.02;
  p.slosh.period_s = 8.0;
  p.slosh.direction_deg = 90.0;
  Disturbances d(p, 1);
  d.step(2.0);  // a quarter period: the peak
  EXPECT_NEAR(d.slosh_current_W_m_s().y(), 0.02, 1e-12);
  EXPECT_NEAR(d.slosh_current_W_m_s().x(), 0.0, 1e-12);
  d.step(2.0);
  EXPECT_NEAR(d.slosh_current_W_m_s().norm(), 0.0, 1e-12);
  EXPECT_TRUE(d.tether_wrench_B(Eigen::Matrix3d::Identity()).isZero());  // tether disabled
}

TEST(Disturbances, Parses) {
  const auto n = io::YamlNode::parse_string(
      "tether: {enabled: true, mean_force_N: [1, 0], stddev_N: 0.3, time_constant_s: 20, attach_m: [-0.2, 0, 0]}\n"
      "slosh: {enabled: true, amplitude_m_s: 0.01, period_s: 6}\n",
      "d.yaml");
  const auto p = parse_disturbance_params(n);
  EXPECT_TRUE(p.tether.enabled);
  EXPECT_DOUBLE_EQ(p.slosh.period_s, 6.0);
  EXPECT_THROW(parse_disturbance_params(io::YamlNode::parse_string("tether: {enabled: true, drag: 1}\n", "d.yaml")),
               io::ConfigError);
}

}  // namespace
}  // namespace netpen::sim
