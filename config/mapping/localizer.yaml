# netpen map-based localizer (mapping::Localizer), the documented default.
# A scenario carries the same keys in its `localizer:` section. Every key is required.
# Pixel values are in distorted (as-detected) pixels; docs/mapping.md explains each stage.
localizer:
  corner_sigma_px: 0.5        # 1-sigma corner noise of the detector; sets the covariance scale
  robust_loss: huber          # none | huber | cauchy, on each TAG: its 8 whitened corner residuals are one block
  loss_scale: 2.0             # threshold on the block's norm, in sigmas. The block's squared norm is chi2 with 8
                              # dof under the noise model (mean 8), so at 2 the loss is linear for most tags: each
                              # tag pulls with a force bounded in its residual norm. This is kept on purpose (tank-loop:
                              # tags at the net corners are partly hidden by their neighbour, 3+ tag RMSE 1.9 mm at 2,
                              # 2.4 mm at 4.5 = the chi2_8 99 % point); the price is a conservative covariance (mean
                              # NEES ~5 instead of 6, tests/mapping/test_localizer.cpp)
  max_hamming: 0              # detections with more corrected bits are dropped (counted invalid)
  min_decision_margin: 0.0    # libapriltag decision margin below this: dropped
  consensus_px: 20.0          # a tag supports a pose hypothesis if its corner RMS is below this
  reject_px: 2.5              # after refinement, a tag with a larger corner RMS is rejected
  prev_max_age_s: 0.5         # the previous estimate seeds and tie-breaks if at most this old
  prev_max_rotation_deg: 15.0 # ...and only for hypotheses within this rotation of it
  max_tilt_deg: 30.0          # hypotheses tilted more than this from the gravity hint are dropped
  min_flip_chi2_gap: 16.0     # one tag, flip not decided by history or gravity: the other IPPE solution must have a
                              # chi2 (sum of squared corner errors / corner_sigma_px^2) larger by this, else no pose
  max_iterations: 10          # Ceres iterations per frame
  map_uncertainty: true       # add the map's own error to the covariance: each used tag's pose sigmas (from the map
                              # file) pushed through the pose's sensitivity to that tag (docs/mapping.md)
  chi2_inflation_min_dof: 10  # from this many degrees of freedom (8 per tag - 6: two tags give 10), a fit whose chi2
                              # exceeds chi2_inflation_quantile of its distribution has the corner part of the
                              # covariance multiplied by the reduced chi2 (chi2/dof); 0 = never
  chi2_inflation_quantile: 0.95  # the test's quantile: a right noise model is inflated in 5 % of frames
  covariance_scale: 1.0       # multiplies the reported covariance (unmodelled errors, e.g. turbidity)
