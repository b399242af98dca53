# The net inspector (inspect::NetInspectorParams; docs/inspection.md, "Detection on images").
# Used by `netpen inspect --config FILE`. Every key is optional (the values below are the built-in
# defaults) and unknown keys are rejected.
inspector:
  polarity: auto            # auto | dark | bright: the twine's side of the local contrast; auto picks
                            # per image the side with the heavier tail (the twine is the minority)
  window_pitches: 2.0       # local-contrast window, in mesh pitches (from the hint or the measured pitch)
  default_window_px: 15     # the first pass's window when no pitch hint is given (odd px)
  min_window_px: 5          # the window is clamped to [min, max] px
  max_window_px: 151
  presmooth_sigma_px: 0.0   # Gaussian pre-smoothing against sensor noise (px; 0 = none)
  offset_dn: 3.0            # twine: the residual averaged along rows or along columns over line_px
  noise_k: 2.5              # pixels is at least offset_dn grey levels beyond the local mean, on the twine's
  line_px: 5                # side, and noise_k noise sigmas (MAD of neighbour differences, / sqrt(line_px))
  close_gaps: true          # bridge one-pixel breaks in the twine mask (3 x 3 closing)
  min_contrast_k: 2.0       # the dim border region with local contrast below this many noise sigmas
                            # is not inspected (0 = inspect everything)
  min_opening_area_px: 3.0  # smaller openings are noise (px^2)
  min_openings: 30          # the net is resolved with at least this many intact openings ...
  min_median_area_px: 6.0   # ... whose median area is at least this (px^2)
  torn_min_ratio: 1.6       # an opening this many median openings or more is a torn twine ...
  hole_min_ratio: 3.2       # ... and from this many on, a hole
  min_robust_z: 4.0         # and in either case this many robust sigmas (1.4826 MAD) above the median
  max_hole_ratio: 4000.0    # larger "holes" are the net's edge or open water: dropped
  solid_max_level: 0.5      # a large region darker than this fraction of the way from the twine's to the
                            # openings' mean intensity is solid growth (fouling), not a hole
  confirm_ring_pitches: 1.5        # a torn-twine / hole candidate is confirmed when at least
  confirm_min_intact_fraction: 0.6 # this fraction of the openings' pixels within this many pitches
                                   # of it are intact openings (a resolved net around it)
  fouling_cell_px: 32       # fouling grid cell (px); rows and columns from the image size
  fouling_min_net_fraction: 0.5  # a cell's fraction is defined when at least this much of it is net
  fouling_min_fraction: 0.5      # cells at or above this fouling fraction form fouling detections
  outline_epsilon_px: 0.7   # detection outline simplification (px)
  max_detections: 64        # per frame, largest first; the rest are counted as dropped
