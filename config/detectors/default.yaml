# AprilTag front-end settings (vision::TagDetectorParams and vision::TagPoseParams).
# Used by `netpen detect --config FILE`; a scenario embeds the same two sections. Every key is
# optional (the values below are the built-in defaults) and unknown keys are rejected.
detector:
  family: tag36h11      # tag36h11 | tag36h10 | tag25h9 | tag16h5 | tagCircle21h7 | tagCircle49h12 |
                        # tagCustom48h12 | tagStandard41h12 | tagStandard52h13 (libapriltag 3.3 has no ArUco)
  decimate: 2.0         # quad_decimate, >= 1: quad search on a subsampled image (speed)
  sigma: 0.0            # quad_sigma: Gaussian blur (> 0) or sharpening (< 0) before the quad search
  refine_edges: true    # snap quad edges to full-resolution gradients (needed with decimate > 1)
  sharpening: 0.25      # decode_sharpening
  threads: 1            # libapriltag worker threads
  min_area_px: 100.0    # drop quads smaller than this (px^2, distorted image)
  max_hamming: 1        # bit errors corrected and accepted, 0..3
  min_margin: 10.0      # drop decodes with a lower decision margin
  subpixel_refine: false   # re-fit each edge to bilinear intensity profiles (removes libapriltag 3.3's
                           # -0.125 px refine_edges bias on sharp edges; docs/vision-frontend.md)
  subpixel_window_px: 2.5  # half-width of the profile sampled across each edge
  quad:                 # libapriltag's quad-threshold stage; these are libapriltag 3.3's defaults
    min_cluster_pixels: 5      # drop boundary clusters with fewer points (decimated image)
    max_nmaxima: 10            # corner candidates per cluster (4..100)
    critical_angle_deg: 10.0   # reject quads with a corner angle within this of 0 / 180 deg
    max_line_fit_mse: 10.0     # reject quads whose edges fit worse (px^2)
    min_white_black_diff: 5    # ignore regions with less local contrast (grey levels): the big lever on
                               # net clutter; keep it below your weakest tag's contrast (fast.yaml)
    deglitch: false            # morphological open/close of the threshold image
  roi_tracking:         # TagDetector::track (SIL runner, video in `netpen detect`)
    enabled: false
    full_frame_every: 10       # whole-frame search at least every N frames: new tags within N frames
    margin_px: 4.0             # context around a tag's box, on top of libapriltag's 8 * decimate px
    margin_tag_fraction: 0.05  # ... plus this fraction of the box size
    max_motion_px: 8.0         # ... plus the image motion allowed per frame
tag_pose:
  max_view_angle_deg: 70.0       # drop views more than this off the tag normal (TagSLAM: 20 deg above the plane)
  min_side_px: 20.0              # drop tags whose shortest side is below this (flip-prone)
  max_ambiguity_ratio: 0.3       # with the two IPPE poses this close in error ...
  max_flip_angle_deg: 10.0       # ... and this far apart, the pose may be the mirrored one: drop
  max_reprojection_rms_px: 1.5   # the best pose must explain the corners to this RMS
