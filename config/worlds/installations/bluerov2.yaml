# SIMULATED TRUTH: where the simulated BlueROV2's sensors really are (io::Installation). The world
# file names it with `installation:`; the renderer's camera mount and the simulated IMU, depth
# sensor and DVL mounts come from here. The onboard side believes config/installations/bluerov2.yaml;
# edit this file alone to simulate a mounting error the crew does not know about.
frames:
  body: {}
  camera0: {parent: body, position_m: [0.05, 0.0, 0.0], rotation: [[0, 0, 1], [1, 0, 0], [0, 1, 0]]}
  imu: {parent: body, position_m: [0.0, 0.0, 0.0]}
  depth: {parent: body, position_m: [0.0, 0.0, 0.0]}
  dvl: {parent: body, position_m: [0.0, 0.0, 0.0]}
