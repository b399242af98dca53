# Example of a calibration in ROS camera_info YAML, exactly as camera_calibration writes it
# (ost.yaml). netpen reads it with `netpen detect --camera FILE`. Without netpen_T_rig_camera the
# extrinsic is the identity. distortion_model may be plumb_bob (5 coefficients k1 k2 p1 p2 k3),
# rational_polynomial (8), equidistant (4: k1..k4) or none.
image_width: 1280
image_height: 720
camera_name: narrow_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [912.4, 0.0, 641.2, 0.0, 911.8, 358.9, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0.1021, -0.2214, 0.0011, -0.0007, 0.0934]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
projection_matrix:
  rows: 3
  cols: 4
  data: [918.0, 0.0, 640.7, 0.0, 0.0, 917.5, 358.2, 0.0, 0.0, 0.0, 1.0, 0.0]
