#include "netpen/onboard/scenario_profile.hpp"

#include "netpen/io/yaml_node.hpp"
#include "netpen/planning/mission_params.hpp"
#include "netpen/planning/net_boundary.hpp"

namespace netpen::onboard {

OnboardProfile load_scenario_profile(const std::filesystem::path& scenario_path) {
  const io::YamlNode root = io::YamlNode::load_file(scenario_path);
  OnboardProfile p = load_onboard_profile(root.get_path("onboard").string());
  if (const auto m = root.find("mission")) {
    p.mission = planning::parse_mission_params(*m, planning::NetBoundary::from_net_spec(p.net));
  }
  return p;
}

}  // namespace netpen::onboard
