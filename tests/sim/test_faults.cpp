// sim::FaultSchedule: the fault SPEC grammar and the scenario list (the contract with `netpen
// campaign`), the queries by time, and each world-side injection as the simulator's outputs show it
// (plant thrust, ESC telemetry, the rendered image).
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "netpen/core/angles.hpp"
#include "netpen/io/yaml_node.hpp"
#include "netpen/model/vehicle_params.hpp"
#include "netpen/sim/faults.hpp"
#include "netpen/sim/plant.hpp"
#include "netpen/sim/sensors/nav_sensors.hpp"

namespace netpen::sim {
namespace {

std::string error_of(const std::string& spec) {
  try {
    parse_fault_spec(spec);
  } catch (const io::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(FaultSpec, ParsesTheContractsExamples) {
  const FaultSpec a = parse_fault_spec("no_tags@20+10");
  EXPECT_EQ(a.kind, FaultKind::kNoTags);
  EXPECT_EQ(a.start_s, 20.0);
  ASSERT_TRUE(a.duration_s);
  EXPECT_EQ(*a.duration_s, 10.0);
  EXPECT_EQ(a.end_s(), 30.0);
  EXPECT_EQ(a.spec, "no_tags@20+10");
  EXPECT_TRUE(a.active(20.0));
  EXPECT_TRUE(a.active(29.999));
  EXPECT_FALSE(a.active(30.0));
  EXPECT_FALSE(a.active(19.999));

  const FaultSpec d = parse_fault_spec("thruster_dead@30,thruster=2");
  EXPECT_TRUE(d.permanent());
  EXPECT_TRUE(std::isinf(d.end_s()));
  EXPECT_EQ(d.int_param("thruster"), 2);

  const FaultSpec w = parse_fault_spec("thruster_weak@30,thruster=2,scale=0.5");
  EXPECT_EQ(w.param("scale"), 0.5);
  EXPECT_EQ(parse_fault_spec("thruster_weak@30,thruster=2").param("scale"), 0.5);  // the default
  const FaultSpec m = parse_fault_spec("tag_moved@0,tag=3,offset_m=0.3");
  EXPECT_EQ(m.int_param("tag"), 3);
  EXPECT_EQ(m.param("offset_m"), 0.3);
  EXPECT_EQ(parse_fault_spec("tag_spoof@20+10,tag=5,offset_m=1.0").param("offset_m"), 1.0);
  EXPECT_EQ(parse_fault_spec("camera_latency@20+10,extra_s=0.15").param("extra_s"), 0.15);
  const FaultSpec c = parse_fault_spec("current_step@30,speed_m_s=0.3,direction_deg=90");
  EXPECT_EQ(c.param("speed_m_s"), 0.3);
  EXPECT_EQ(c.param("direction_deg"), 90.0);
  EXPECT_EQ(parse_fault_spec("brownout@30,scale=0.7").param("scale"), 0.7);
  for (const char* s : {"camera_freeze@30+5", "camera_loss@30+8", "imu_dropout@25+2", "depth_stuck@20+15",
                        "dvl_loss@20+10", "no_tags@0.5+0.25"}) {
    EXPECT_NO_THROW(parse_fault_spec(s)) << s;
  }
}

TEST(FaultSpec, RejectsBadSpecsWithTheSpecAndTheReason) {
  struct Case {
    const char* spec;
    const char* says;
  };
  for (const Case& c : {Case{"x@", "--fault 'x@': unknown fault 'x' (known: no_tags, camera_freeze"},
                        Case{"no_tags", "no '@'"},
                        Case{"no_tags@", "no start time"},
                        Case{"no_tags@-1", "start time '-1'"},
                        Case{"no_tags@abc", "start time 'abc'"},
                        Case{"no_tags@5+0", "duration '0'"},
                        Case{"no_tags@5+nan", "duration 'nan'"},
                        Case{"no_tags@5+inf", "duration 'inf'"},
                        Case{"no_tags@5,scale=1", "unknown parameter 'scale' for no_tags (known: none)"},
                        Case{"thruster_dead@5", "thruster_dead needs thruster=VALUE, [1, 6] (an integer)"},
                        Case{"thruster_dead@5,thruster=7", "thruster: must be in [1, 6]"},
                        Case{"thruster_dead@5,thruster=1.5", "thruster: must be in [1, 6] (an integer), got 1.5"},
                        Case{"thruster_dead@5,thruster=1,thruster=2", "given twice"},
                        Case{"thruster_weak@5,thruster=1,scale=1.5", "scale: must be in [0, 1]"},
                        Case{"brownout@5,scale", "'scale' is not KEY=VALUE"},
                        Case{"brownout@5,scale=", "scale: '' is not a finite number"},
                        Case{"brownout@5,=3", "'=3' is not KEY=VALUE"},
                        Case{"tag_moved@0", "tag_moved needs tag=VALUE"},
                        Case{"camera_latency@1,extra_s=2", "extra_s: must be in [0, 1]"}}) {
    const std::string e = error_of(c.spec);
    EXPECT_NE(e.find(c.says), std::string::npos) << c.spec << " -> " << e;
    EXPECT_EQ(e.rfind("--fault '" + std::string(c.spec) + "': ", 0), 0u) << e;
  }
  // The unknown-name message lists every name.
  const std::string e = error_of("bogus@1");
  for (const std::string& n : fault_names()) EXPECT_NE(e.find(n), std::string::npos) << n;
}

TEST(FaultList, ParsesTheScenarioListWithTheSameMeaning) {
  const io::YamlNode root = io::YamlNode::parse_string(
      "faults:\n"
      "  - {name: no_tags, start_s: 20, duration_s: 10}\n"
      "  - {name: thruster_weak, start_s: 30, thruster: 2, scale: 0.5}\n"
      "  - {name: current_step, start_s: 30}\n",
      "s.yaml");
  const std::vector<FaultSpec> v = parse_fault_list(root.at("faults"));
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[0].spec, "no_tags@20+10");
  EXPECT_EQ(v[1].spec, "thruster_weak@30,thruster=2,scale=0.5");
  EXPECT_EQ(v[2].spec, "current_step@30,speed_m_s=0.3,direction_deg=0");
  // The written spec reads back to the same fault.
  for (const FaultSpec& f : v) {
    const FaultSpec g = parse_fault_spec(f.spec);
    EXPECT_EQ(g.kind, f.kind);
    EXPECT_EQ(g.start_s, f.start_s);
    EXPECT_EQ(g.duration_s, f.duration_s);
    EXPECT_EQ(g.params, f.params);
  }
  EXPECT_EQ(v[1].origin, "s.yaml:3: faults[1]");
}

TEST(FaultList, ErrorsNameTheFileLineAndKey) {
  const auto err = [](const std::string& text) -> std::string {
    try {
      parse_fault_list(io::YamlNode::parse_string(text, "s.yaml").at("faults"));
    } catch (const io::ConfigError& e) {
      return e.what();
    }
    return "";
  };
  const std::string head = "faults:\n  - {name: no_tags, start_s: 1}\n  - {name: no_tags, start_s: 2}\n";
  EXPECT_NE(err(head + "  - {name: no_tags, start_s: -1}\n").find("s.yaml:4: faults[2].start_s: "), std::string::npos)
      << err(head + "  - {name: no_tags, start_s: -1}\n");
  EXPECT_NE(err(head + "  - {name: nope, start_s: 1}\n").find("s.yaml:4: faults[2].name: unknown fault 'nope' (known: "),
            std::string::npos);
  EXPECT_NE(err(head + "  - {name: thruster_dead, start_s: 1}\n").find("s.yaml:4: faults[2]: thruster_dead needs `thruster`"),
            std::string::npos);
  EXPECT_NE(err(head + "  - {name: thruster_dead, start_s: 1, thruster: 9}\n").find("faults[2].thruster: "),
            std::string::npos);
  EXPECT_NE(err(head + "  - {name: no_tags, start_s: 1, scale: 2}\n").find("faults[2].scale: unknown key for no_tags"),
            std::string::npos);
  EXPECT_NE(err(head + "  - {name: no_tags, start_s: 1, duration_s: 0}\n").find("faults[2].duration_s: "),
            std::string::npos);
  EXPECT_NE(err("faults: {name: no_tags}\n").find("s.yaml:1: faults: expected a list"), std::string::npos);
}

TEST(FaultSchedule, QueriesCombineFaultsOfOneKind) {
  const FaultSchedule s({parse_fault_spec("thruster_weak@10+10,thruster=2,scale=0.5"),
                         parse_fault_spec("thruster_dead@15,thruster=3"), parse_fault_spec("brownout@12+2,scale=0.8"),
                         parse_fault_spec("camera_latency@5+5,extra_s=0.1"),
                         parse_fault_spec("camera_latency@8+5,extra_s=0.05"),
                         parse_fault_spec("current_step@1,speed_m_s=0.3,direction_deg=90"),
                         parse_fault_spec("imu_dropout@3+2")});
  const auto scale_at = [&](double t) { return s.thrust_scale(t); };
  EXPECT_EQ(scale_at(9.0), (std::array<double, 6>{1, 1, 1, 1, 1, 1}));
  EXPECT_EQ(scale_at(11.0), (std::array<double, 6>{1, 0.5, 1, 1, 1, 1}));
  const auto b = scale_at(13.0);
  EXPECT_DOUBLE_EQ(b[1], 0.4);
  EXPECT_DOUBLE_EQ(b[0], 0.8);
  EXPECT_EQ(scale_at(16.0), (std::array<double, 6>{1, 0.5, 0, 1, 1, 1}));
  EXPECT_EQ(scale_at(100.0), (std::array<double, 6>{1, 1, 0, 1, 1, 1}));
  EXPECT_DOUBLE_EQ(s.extra_camera_latency_s(6.0), 0.1);
  EXPECT_DOUBLE_EQ(s.extra_camera_latency_s(9.0), 0.15);
  EXPECT_DOUBLE_EQ(s.extra_camera_latency_s(12.0), 0.05);
  EXPECT_EQ(s.extra_camera_latency_s(13.0), 0.0);
  EXPECT_TRUE(s.current_W_m_s(0.5).isZero());
  EXPECT_NEAR((s.current_W_m_s(2.0) - Eigen::Vector3d(0, 0.3, 0)).norm(), 0.0, 1e-12);  // 90 deg: toward +y (east)
  EXPECT_FALSE(s.active(FaultKind::kImuDropout, 2.999));
  EXPECT_TRUE(s.active(FaultKind::kImuDropout, 3.0));
  EXPECT_FALSE(s.active(FaultKind::kImuDropout, 5.0));
  EXPECT_FALSE(s.active(FaultKind::kCameraLoss, 4.0));
  // Events: starts and ends, once each, in time order.
  const auto ev = s.events_between(0.0, 1e9);
  EXPECT_EQ(ev.size(), 7u + 5u);  // 7 starts, 5 ends (two permanent)
  for (std::size_t i = 1; i < ev.size(); ++i) EXPECT_LE(ev[i - 1].t_s, ev[i].t_s);
  const auto at3 = s.events_between(3.0, 3.001);
  ASSERT_EQ(at3.size(), 1u);
  EXPECT_TRUE(at3[0].start);
  EXPECT_EQ(fault_event_text(s, at3[0]), "fault start: imu_dropout@3+2");
  EXPECT_TRUE(s.events_between(3.001, 4.9).empty());
}

WorldSpec two_tags() {
  WorldSpec w;
  TagPlacement a;
  a.id = 3;
  a.size_m = 0.1;
  a.X_WT.linear() = vertical_tag_rotation(Eigen::Vector2d(0, 1));
  a.X_WT.translation() = Eigen::Vector3d(1, 0, 0.3);
  TagPlacement b = a;
  b.id = 5;
  b.X_WT.translation() = Eigen::Vector3d(2, 0, 0.3);
  w.tags = {a, b};
  return w;
}

TEST(FaultSchedule, WorldFaultsMoveCopyAndHideTags) {
  const WorldSpec truth = two_tags();
  const FaultSchedule s({parse_fault_spec("tag_moved@1,tag=3,offset_m=0.3"), parse_fault_spec("tag_spoof@2+1,tag=5,offset_m=1.0"),
                         parse_fault_spec("no_tags@4+1")});
  EXPECT_NO_THROW(s.validate(truth));
  EXPECT_THROW(FaultSchedule({parse_fault_spec("tag_moved@1,tag=99")}).validate(truth), io::ConfigError);
  EXPECT_TRUE(s.world_faults_active(0.5).empty());
  const WorldSpec w0 = s.world_at(truth, 0.5);
  ASSERT_EQ(w0.tags.size(), 2u);
  EXPECT_TRUE(w0.tags[0].X_WT.isApprox(truth.tags[0].X_WT));
  // Moved 0.3 m along its own x axis, orientation unchanged; the other tag untouched.
  const WorldSpec w1 = s.world_at(truth, 1.5);
  const Eigen::Vector3d d = w1.tags[0].X_WT.translation() - truth.tags[0].X_WT.translation();
  EXPECT_NEAR(d.norm(), 0.3, 1e-12);
  EXPECT_NEAR(d.dot(truth.tags[0].X_WT.linear().col(0)), 0.3, 1e-12);
  EXPECT_TRUE(w1.tags[0].X_WT.linear().isApprox(truth.tags[0].X_WT.linear()));
  EXPECT_TRUE(w1.tags[1].X_WT.isApprox(truth.tags[1].X_WT));
  // A second tag 5, 1 m along x; the real one stays.
  const WorldSpec w2 = s.world_at(truth, 2.5);
  ASSERT_EQ(w2.tags.size(), 3u);
  EXPECT_EQ(w2.tags[2].id, 5);
  EXPECT_NEAR((w2.tags[2].X_WT.translation() - truth.tags[1].X_WT.translation()).norm(), 1.0, 1e-12);
  EXPECT_EQ(s.world_faults_active(2.5), (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(s.world_at(truth, 3.5).tags.size(), 2u);
  EXPECT_TRUE(s.world_at(truth, 4.5).tags.empty());
  EXPECT_EQ(s.world_at(truth, 5.5).tags.size(), 2u);
}

TEST(FaultInjection, DeadAndWeakThrustersShowInThePlantAndTheEscTelemetry) {
  const model::VehicleParams v = model::load_vehicle_params(std::string(NETPEN_CONFIG_DIR) + "/vehicles/bluerov2.yaml");
  PlantParams pp;
  Plant healthy(v, pp, TruthState{});
  Plant faulty(v, pp, TruthState{});
  const FaultSchedule s({parse_fault_spec("thruster_dead@0,thruster=2"), parse_fault_spec("thruster_weak@0,thruster=5,scale=0.5")});
  faulty.set_thrust_scale(s.thrust_scale(0.0));
  ThrusterCommands cmd{0.5, 0.5, -0.5, -0.5, 0.6, 0.6};
  for (int i = 0; i < 2000; ++i) {  // 2 s: the spin-up lag (0.1 s) has settled
    healthy.step(cmd);
    faulty.step(cmd);
  }
  EXPECT_GT(std::abs(healthy.thrust_N()[1]), 5.0);
  EXPECT_NEAR(faulty.thrust_N()[1], 0.0, 1e-9);
  EXPECT_NEAR(faulty.thrust_N()[4], 0.5 * healthy.thrust_N()[4], 1e-3 * std::abs(healthy.thrust_N()[4]));
  EXPECT_NEAR(faulty.thrust_N()[0], healthy.thrust_N()[0], 1e-9);
  EXPECT_THROW(faulty.set_thrust_scale({1, 1, 1, 1, 1, 1.5}), std::invalid_argument);

  EscParams ep;
  ep.enabled = true;
  ep.noise_rpm = 0.0;
  EscSim esc(ep, 7);
  const EscTelemetry h = esc.measure(0, healthy.thrust_N(), healthy.t200());
  const EscTelemetry f = esc.measure(0, faulty.thrust_N(), faulty.t200());
  EXPECT_GT(std::abs(h.rpm[1]), 1000.0);
  EXPECT_EQ(f.rpm[1], 0.0);
  EXPECT_NEAR(f.rpm[4] / h.rpm[4], std::sqrt(0.5), 1e-3);  // thrust ~ rpm^2
  // Full thrust reads rpm_at_max_thrust on either side; the sign follows the thrust.
  model::ThrustVector full{};
  full[0] = healthy.t200().max_forward_thrust_N();
  full[1] = healthy.t200().max_reverse_thrust_N();
  const EscTelemetry fr = esc.measure(0, full, healthy.t200());
  EXPECT_NEAR(fr.rpm[0], ep.rpm_at_max_thrust, 1e-9);
  EXPECT_NEAR(fr.rpm[1], -ep.rpm_at_max_thrust, 1e-9);
  EXPECT_EQ(fr.rpm[2], 0.0);
}

}  // namespace
}  // namespace netpen::sim
