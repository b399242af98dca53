// Prints the per-image detection figure (docs/inspection.md, "Detection on images"):
//   eval_inspect_renders [DUMP_DIR]
#include <chrono>
#include <cstdio>

#include "render_eval.hpp"

int main(int argc, char** argv) {
  using namespace netpen;
  using inspect::testing::EvalCase;
  const std::string dump = argc > 1 ? argv[1] : "";
  std::printf("| world | water | range m | damage | size m | views | resolved | found | kind right | false / image | worst ms |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const char* world : {"tank", "sea-cage"}) {
    for (const char* water : {"", "coastal", "harbour"}) {
      if (std::string(world) == "tank" && std::string(water) != "") continue;
      for (double range : {1.0, 2.0, 3.0}) {
        if (std::string(world) == "tank" && range > 1.0) continue;  // the tank is 1.7 m wide
        for (double size : {0.0, 0.025, 0.05, 0.1, 0.5}) {
          for (NetDamageKind kind : {NetDamageKind::kHole, NetDamageKind::kTornTwine, NetDamageKind::kFouling}) {
            if (size == 0.0 && kind != NetDamageKind::kHole) continue;
            if (kind == NetDamageKind::kTornTwine && size != 0.025) continue;
            if (kind == NetDamageKind::kFouling && size != 0.5) continue;
            if (std::string(world) == "tank" && size > 0.3) continue;  // the tank's net is 0.61 m deep
            EvalCase c;
            c.world = world;
            c.water = water;
            c.range_m = range;
            c.size_m = size;
            c.kind = kind;
            c.views = 10;
            c.dump_dir = dump;
            const auto r = inspect::testing::run_eval(c);
            std::printf("| %s | %s | %.0f | %s | %.3f | %d | %d | %d | %d | %.1f | %.1f |\n", world,
                        *water ? water : "world's", range, size > 0 ? to_string(kind) : "none", size, r.views,
                        r.resolved, r.found, r.kind_right, static_cast<double>(r.false_detections) / r.views,
                        r.worst_ms);
            std::fflush(stdout);
          }
        }
      }
    }
  }
}
