# findings:: parameters (src/netpen/findings/params.hpp): placing the net inspector's detections on
# the believed net, merging them into findings, and the coverage map. Every key is optional; these
# are the defaults. Meaning and derivations: docs/inspection.md.
placement:
  pixel_sigma_px: 1.5       # 1-sigma noise of a detection's centroid per pixel axis
  max_range_m: 6.0          # detections whose ray hits the net farther than this are not placed
  min_cos_incidence: 0.25   # nor those hitting at a grazing angle (cos of the angle to the panel normal)
  jacobian_step_rad: 1.0e-4 # central-difference steps of the (arc, depth) Jacobian
  jacobian_step_m: 1.0e-3
  jacobian_step_px: 0.5
merging:
  gate_mahalanobis: 3.0     # a sighting joins the nearest compatible finding within this Mahalanobis distance
  gate_min_sigma_m: 0.05    # added in quadrature to both axes of the gate's covariance
  confirm_sightings: 3      # frames that must see a finding ...
  confirm_window_s: 3.0     # ... within this window to confirm it,
  confirm_min_detection_rate: 0.5 # ... in at least this fraction of the window's frames that looked at it (0 = off)
  look_margin_px: 16.0      # a frame looks at a finding when its believed position projects this far inside the image
  retract_below_rate: 0.2   # a confirmed finding seen in fewer than this fraction of its looks ...
  retract_min_looks: 40     # ... once looked at this often, is retracted to a candidate (0 rate = never)
  candidate_timeout_s: 5.0  # unconfirmed candidates unseen this long are dropped
  crop_margin: 0.5          # crop = the outline's bounding box grown by this fraction per side
  crop_min_side_px: 32
  crop_max_side_px: 160     # bigger crops are scaled down to this side
coverage:
  cell_size_m: 0.25         # grid cell, along the net and in depth
  footprint_cols: 17        # rays cast per frame (a cols x rows grid of pixels over the image)
  footprint_rows: 13
  pixels_per_mesh: 4.0      # pixels across a mesh opening needed to resolve it
  resolve_threshold_m: 0.0275 # a cell is seen once a mesh this small was resolvable there (the 27.5 mm mesh)
  max_range_m: 6.0          # visibility: rays beyond this see nothing
  band_margin_m: 0.5        # the planned band: the mission's depth layers, extended by this up and down
  require_net_resolved: true  # only frames whose inspection resolved the net add coverage
  revisit_standoff_m: 1.0   # second-pass waypoints this far off the net, facing it
