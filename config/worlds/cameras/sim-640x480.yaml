# SIMULATED TRUTH: the camera the simulator renders with (sim::SimWorld, config/worlds/): its true
# intrinsics, distortion and mount on the vehicle. This is not the onboard calibration. The onboard
# stack undistorts and solves tag poses with config/cameras/sim-640x480.yaml, named by the onboard
# profile. The two files hold the same numbers today; edit this one to simulate a calibration error
# (a focal length, a distortion coefficient or a mount that differs from the calibration).
#
# The simulated BlueROV2 low-light camera.
# Format: ROS camera_info YAML, as written by camera_calibration. Loaded by vision::load_camera_file();
# every key is validated.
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
# The mount is not here: the world's installation file (config/worlds/installations/) places this
# camera on the body as its frame camera0.
