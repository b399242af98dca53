# netpen tag map (TagSLAM poses.yaml schema). Frame: ENU map (x east, y north, z up);
# rotation = rotation vector (rad) of R_ET (tag T in this file's ENU map frame E); *_noise = 1-sigma (m, rad).
# quality = netpen extension: observations used and corner reprojection RMS (px).
bodies:
  - map:
      is_static: true
      type: simple
      tags:
        - id: 0
          size: 0.15
          pose:
            position:
              x: 0.0
              y: 2.0
              z: -1.0
            rotation:
              x: 1.2092
              y: 1.2092
              z: 1.2092
            position_noise:
              x: 0.001
              y: 0.002
              z: 0.001
            rotation_noise:
              x: 0.001
              y: 0.001
              z: 0.003
          quality:
            observations: 10
            reprojection_rms_px: 0.4
# end of netpen tag map: 1 tags
