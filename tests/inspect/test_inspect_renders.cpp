// inspect::NetInspector on the camera renderer's frames of damaged net (render_eval.hpp): truth damage
// projected through the true camera. The figures are docs/inspection.md's ("Detection on images");
// these are their floors at 1 m in the sea cage's coastal water, where the mesh is resolved.
#include <gtest/gtest.h>

#include "render_eval.hpp"

namespace netpen::inspect {
namespace {

using testing::EvalCase;
using testing::run_eval;

EvalCase at_1m(double size, NetDamageKind kind = NetDamageKind::kHole) {
  EvalCase c;
  c.world = "sea-cage";
  c.range_m = 1.0;
  c.size_m = size;
  c.kind = kind;
  c.views = 6;
  return c;
}

TEST(InspectRenders, HolesOf5And10CmAreFoundAt1mInCoastalWater) {
  for (double size : {0.05, 0.1}) {
    const auto r = run_eval(at_1m(size));
    EXPECT_EQ(r.resolved, r.views) << size;
    EXPECT_GE(r.found, r.views - 1) << size;
    EXPECT_GE(r.kind_right, r.views - 1) << size;
    EXPECT_LE(r.false_detections, r.views) << size;  // at most one false detection per image
  }
}

TEST(InspectRenders, IntactNetGivesFewFalseDetections) {
  const auto r = run_eval(at_1m(0.0));
  EXPECT_EQ(r.resolved, r.views);
  EXPECT_LE(r.false_detections, r.views / 2);
}

TEST(InspectRenders, FoulingPatchIsFound) {
  const auto r = run_eval(at_1m(0.5, NetDamageKind::kFouling));
  EXPECT_GE(r.found, r.views - 1);  // found; its kind at sea is often "hole" (docs/inspection.md)
}

}  // namespace
}  // namespace netpen::inspect
