# AprilTag front end tuned for speed in clear water (the tank; issue #8's real-time factor), measured
# on tank-line frames by bench/bench_detect (docs/vision-frontend.md). Same keys as default.yaml; a
# scenario embeds the `detector:` section. Two independent levers:
detector:
  family: tag36h11
  decimate: 2.0
  refine_edges: true
  threads: 1
  # 1. Region-of-interest tracking (TagDetector::track): search only around last frame's tags, the
  #    whole frame every 10 frames (a new tag is found within 0.5 s at 20 Hz) or when a crop loses a
  #    tag. Scene-independent; corners equal full-frame corners. tank-line: 7.0 -> 2.6 ms/frame.
  roi_tracking:
    enabled: true
    full_frame_every: 10
    margin_px: 4.0
    margin_tag_fraction: 0.05
    max_motion_px: 8.0      # 0.1 m/s sway at 0.5 m and 20 Hz moves a tag ~4 px per frame
  # 2. Contrast pre-filter: libapriltag ignores regions whose local (3x3 threshold tiles, 24 px at
  #    decimate 2) max - min is below min_white_black_diff. In the tank the net mesh has a local
  #    contrast of ~36 grey levels (median) and the tags ~180, so 60 removes the mesh from the quad
  #    search (tank-line: 7.0 -> 1.3 ms full frame). It is scene-dependent: it must stay below the
  #    weakest tag contrast to be detected. In harbour water (bench_detect BM_Harbour) 60 loses 3 of
  #    4 tags; use the default (5) there, or measure your water first.
  quad:
    min_white_black_diff: 60
