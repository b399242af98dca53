// netpen: the command-line entry point. Thin by design; see commands.hpp.
#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "netpen/io/yaml_node.hpp"

#ifndef NETPEN_VERSION
#define NETPEN_VERSION "0.0.0"
#endif

int main(int argc, char** argv) {
  // Line-buffered even into a pipe or file, so long experiments report as they go.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  CLI::App app{"netpen: navigation stack and simulator for ROV net-cage inspection"};
  app.set_version_flag("--version", std::string("netpen ") + NETPEN_VERSION);
  app.require_subcommand(1);
  app.fallthrough(false);
  netpen::app::register_plant(app);
  netpen::app::register_render(app);
  netpen::app::register_detect(app);
  netpen::app::register_inspect(app);
  netpen::app::register_survey(app);
  netpen::app::register_map(app);
  netpen::app::register_tagslam_compare(app);
  netpen::app::register_plan(app);
  netpen::app::register_run(app);
  netpen::app::register_experiment(app);
  netpen::app::register_ekf_study(app);
  netpen::app::register_replay(app);
  netpen::app::register_mavlink_inspect(app);
  netpen::app::register_score_flight(app);
  netpen::app::register_camera_probe(app);
  netpen::app::register_vehicle(app);
  netpen::app::register_dvl_inspect(app);
  netpen::app::register_sim_vehicle(app);
  netpen::app::register_campaign(app);
  netpen::app::register_report(app);
  netpen::app::register_bag_info(app);
  netpen::app::register_ros2_localize(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const netpen::app::CommandError& e) {
    std::fprintf(stderr, "netpen: error: %s\n", e.what());
    return e.exit_code();
  } catch (const netpen::io::ConfigError& e) {
    std::fprintf(stderr, "netpen: configuration error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "netpen: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
