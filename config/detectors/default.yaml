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
tag_pose:
  max_view_angle_deg: 70.0       # drop views more than this off the tag normal (TagSLAM: 20 deg above the plane)
  min_side_px: 20.0              # drop tags whose shortest side is below this (flip-prone)
  max_ambiguity_ratio: 0.3       # with the two IPPE poses this close in error ...
  max_flip_angle_deg: 10.0       # ... and this far apart, the pose may be the mirrored one: drop
  max_reprojection_rms_px: 1.5   # the best pose must explain the corners to this RMS
