// netpen map DIR --out map.yaml [--config FILE] [--reference-tag ID]: builds the tag map from a
// survey recording (mapping::MapBuilder) and writes it as a TagSLAM poses.yaml (ENU), then prints a
// per-tag table (observations, reprojection RMS) and totals.
#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "netpen/mapping/map_builder.hpp"
#include "netpen/mapping/recording.hpp"
#include "netpen/mapping/tag_map.hpp"

namespace netpen::app {

namespace {

struct MapOpts {
  std::string dir;
  std::string out;
  std::string config = std::string(NETPEN_CONFIG_DIR) + "/mapping/map-builder.yaml";
  std::optional<int> reference_tag;
};

void run_map(const MapOpts& o) {
  mapping::MapBuilderParams params = mapping::load_map_builder_params(o.config);
  if (o.reference_tag) {
    if (*o.reference_tag != params.reference_tag_id) {
      // The tag id changes but the pose does not: the config's reference pose applies to the new id.
      std::fprintf(stderr, "netpen map: reference tag %d (pose from %s)\n", *o.reference_tag, o.config.c_str());
    }
    params.reference_tag_id = *o.reference_tag;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const mapping::SurveyRecording rec = mapping::read_recording(o.dir);
  const auto t1 = std::chrono::steady_clock::now();
  mapping::MapBuildReport report;
  mapping::TagMap map;
  try {
    map = mapping::MapBuilder(params).build(rec, &report);
  } catch (const std::runtime_error& e) {
    throw CommandError(std::string(e.what()) + " (recording " + o.dir + ")");
  }
  const auto t2 = std::chrono::steady_clock::now();
  mapping::save_tag_map(map, o.out);

  std::printf("%6s %10s %10s %12s\n", "tag", "seen", "used", "rms_px");
  for (const auto& t : report.tags) {
    if (t.observations_used > 0) {
      std::printf("%6d %10d %10d %12.3f\n", t.id, t.observations_seen, t.observations_used, t.reprojection_rms_px);
    } else {
      std::printf("%6d %10d %10d %12s\n", t.id, t.observations_seen, 0, "not mapped");
    }
  }
  const double read_s = std::chrono::duration<double>(t1 - t0).count();
  const double build_s = std::chrono::duration<double>(t2 - t1).count();
  std::printf("tags mapped: %zu of %zu seen (reference tag: %s)\n", map.tag_count(), report.tags.size(),
              params.reference_tag_id >= 0 ? std::to_string(params.reference_tag_id).c_str() : "none, first keyframe");
  std::printf("frames: %d, rig epochs: %d, keyframes: %d (%d placed)\n", report.frames, report.epochs, report.keyframes,
              report.keyframes_initialized);
  std::printf("observations: %d, invalid %d, rejected before the graph %d, after the solve %d, used %d\n",
              report.observations, report.observations_invalid, report.observations_rejected_init,
              report.observations_rejected_solve, report.observations_used);
  std::printf("priors: depth %d, gravity %d; reprojection RMS %.3f px; solver iterations %d\n", report.depth_priors,
              report.gravity_priors, report.reprojection_rms_px, report.solver_iterations);
  std::printf("time: read %.2f s, build %.2f s; wrote %s\n", read_s, build_s, o.out.c_str());
}

}  // namespace

void register_map(CLI::App& app) {
  auto opts = std::make_shared<MapOpts>();
  CLI::App* cmd = app.add_subcommand("map", "build the tag map (TagSLAM poses.yaml, ENU) from a survey recording");
  cmd->add_option("dir", opts->dir, "survey recording folder (netpen survey, or docs/mapping.md)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--out", opts->out, "output map YAML")->required();
  cmd->add_option("--config", opts->config, "map builder parameters (map_builder: section)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--reference-tag", opts->reference_tag, "anchor the map on this tag id (pose from --config)");
  cmd->callback([opts]() { run_map(*opts); });
}

}  // namespace netpen::app
