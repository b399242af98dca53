# SIMULATED TRUTH: the camera the simulator renders with (sim::SimWorld, config/worlds/): its true
# intrinsics, distortion and mount on the vehicle. This is not the onboard calibration. The onboard
# stack undistorts and solves tag poses with config/cameras/sim-640x480.yaml, named by the onboard
# profile. The two files hold the same numbers today; edit this one to simulate a calibration error
# (a focal length, a distortion coefficient or a mount that differs from the calibration).
#
# The simulated BlueROV2 low-light camera.
# Format: ROS camera_info YAML, as written by camera_calibration, plus one netpen extension key
# (netpen_T_rig_camera). Loaded by vision::load_camera_file(); every key is validated.
#
# 640x480, about 80 deg horizontal field of view: fx = 320 / tan(40 deg) = 381.36 px.
# Mild barrel distortion (k1 < 0); the radial map stays monotonic far past the image corners.
image_width: 640
image_height: 480
camera_name: bluerov2_lowlight_sim
camera_matrix:
  rows: 3
  cols: 3
  data: [381.36, 0.0, 319.5, 0.0, 381.36, 239.5, 0.0, 0.0, 1.0]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.05, 0.01, 0.0005, -0.0003, 0.0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
projection_matrix:
  rows: 3
  cols: 4
  data: [381.36, 0.0, 319.5, 0.0, 0.0, 381.36, 239.5, 0.0, 0.0, 0.0, 1.0, 0.0]
# netpen extension: T_rig_camera, 4x4 row-major, maps camera-frame points (OpenCV: x right, y down,
# z forward) into the rig = body frame (FRD). Forward-looking: camera z = body x, camera x = body y,
# camera y = body z. The optical centre sits 5 cm ahead of the body origin, on the centre line.
netpen_T_rig_camera:
  - [0.0, 0.0, 1.0, 0.05]
  - [1.0, 0.0, 0.0, 0.0]
  - [0.0, 1.0, 0.0, 0.0]
  - [0.0, 0.0, 0.0, 1.0]
