# Example of a Kalibr camchain (camchain-imucam.yaml) with a fisheye camera and a pinhole one.
# netpen reads cam0 by default. T_cam_imu maps IMU-frame points into the camera; netpen takes the
# rig to be the IMU frame, so T_rig_camera = T_cam_imu^-1 unless netpen_T_rig_camera is given.
cam0:
  camera_model: pinhole
  intrinsics: [461.6, 460.3, 363.0, 248.1]
  distortion_model: equidistant
  distortion_coeffs: [-0.0129, 0.0251, -0.0193, 0.0050]
  resolution: [752, 480]
  rostopic: /cam0/image_raw
  T_cam_imu:
    - [0.0, -1.0, 0.0, -0.02]
    - [1.0, 0.0, 0.0, -0.06]
    - [0.0, 0.0, 1.0, 0.01]
    - [0.0, 0.0, 0.0, 1.0]
  timeshift_cam_imu: 0.0017
  cam_overlaps: [1]
cam1:
  camera_model: pinhole
  intrinsics: [457.6, 456.1, 379.9, 255.2]
  distortion_model: radtan
  distortion_coeffs: [-0.2834, 0.0739, 0.00019, 1.76e-05]
  resolution: [752, 480]
  rostopic: /cam1/image_raw
  T_cam_imu:
    - [0.0, -1.0, 0.0, -0.02]
    - [1.0, 0.0, 0.0, 0.05]
    - [0.0, 0.0, 1.0, 0.01]
    - [0.0, 0.0, 0.0, 1.0]
  T_cn_cnm1:
    - [1.0, 0.0, 0.0, -0.11]
    - [0.0, 1.0, 0.0, 0.0]
    - [0.0, 0.0, 1.0, 0.0]
    - [0.0, 0.0, 0.0, 1.0]
  timeshift_cam_imu: 0.0017
  cam_overlaps: [0]
