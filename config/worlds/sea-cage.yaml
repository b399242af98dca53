# Simulated world "sea-cage": what is TRUE at a real-scale net pen (the SINTEF SOLAQUA site,
# NOTES.md), loaded by sim::load_sim_world (docs/simulator.md documents every key). Used by the
# scenario sea-cage. The onboard stack never reads this file: its beliefs are in
# config/onboard/sea-cage.yaml.
#
# A 50 m diameter cage, polygonised with a 5 cm chord error, net from the surface to 15 m, seabed at
# 30 m (the DVL's bottom lock), a Gauss-Markov current around 0.1 m/s. Tags are sparse: one every
# 3 m on each of two rows (2 m and 5 m deep).
name: sea-cage

# The TRUE vehicle and the TRUE camera: copies of the onboard files with the same numbers today
# (paths relative to this file).
vehicle: vehicles/bluerov2.yaml
camera: cameras/sim-640x480.yaml
installation: installations/bluerov2.yaml   # where the sensors TRULY are: camera, IMU, depth, DVL mounts (the frame tree)

# Geometry: no tank (open water). The net is a circle (centre, radius, NED metres) polygonised with
# the fewest vertices whose chord error is <= max_chord_error_m; depths NED z. tag_grids places tags
# every spacing_m along each net edge at each depth, ids counting up from first_id, faces toward the
# cage's interior, their centres offset_m in front of the net.
world:
  net:
    circle: {centre_m: [0.0, 0.0], radius_m: 25.0, max_chord_error_m: 0.05}
    top_depth_m: 0.0
    bottom_depth_m: 15.0
  net_appearance: {mesh_size_m: 0.0275, twine_diameter_m: 0.003, reflectance: 0.5}
  seabed_depth_m: 30.0
  tag_grids:
    - {on: net, first_id: 0, size_m: 0.16, spacing_m: 3.0, depths_m: [2.0, 5.0], facing: inward, offset_m: 0.01}
  # Net damage drawn per seed (issue 21; docs/simulator.md): holes from a missing mesh (2 cm) to a
  # 50 cm tear (log-uniform), torn twines (one mesh), biofouling patches; centres between 1 and 7 m
  # deep, where the inspection laps fly (2 m and 5 m). Its own random stream ("net_damage"): no other
  # per-seed draw moves. Truth for evaluation only; the onboard stack never reads it.
  net_damage_draw:
    holes: {count: 12, size_m: [0.02, 0.5]}
    torn_twines: {count: 8}
    fouling: {count: 6, size_m: [0.3, 1.5], density: [0.3, 0.9]}
    depth_m: [1.0, 7.0]

# The plant's integration rate (Hz) and whether the thrusters' spin-up dynamics are modelled.
plant: {rate_hz: 1000, thruster_dynamics: true}

# The tidal current: mean speed and direction, each a Gauss-Markov process (stddev, time constant).
current:
  mean_speed_m_s: 0.10
  speed_stddev_m_s: 0.03
  speed_time_constant_s: 120.0
  mean_direction_deg: 60.0
  direction_stddev_deg: 20.0
  direction_time_constant_s: 300.0

disturbances:
  # The tether's drag, a slowly varying force (Gauss-Markov, 60 s) applied at its attachment point.
  tether: {enabled: true, mean_force_N: [0.0, 0.0], stddev_N: 1.0, time_constant_s: 60.0, attach_m: [-0.2, 0.0, -0.05]}

# The TRUE sensors: rates, noise densities, biases; the DVL on (bottom lock on the seabed).
sensors:
  imu:                      # Pixhawk-class MEMS IMU (config/sensors/bluerov2-sensors.yaml figures)
    rate_hz: 200
    gyro_noise_density: 1.7e-4
    gyro_bias_random_walk: 2.0e-5
    accel_noise_density: 2.0e-3
    accel_bias_random_walk: 3.0e-4
    gyro_bias_initial_rad_s: [0.002, -0.001, 0.0015]
    accel_bias_initial_m_s2: [0.02, -0.01, 0.03]
  depth: {rate_hz: 50, noise_m: 0.003, resolution_m: 0.0002}
  dvl: {enabled: true, rate_hz: 8, noise_m_s: 0.005, min_range_m: 0.05, max_range_m: 50.0}
  # ESC telemetry (BLHeli_32/AM32 with DShot telemetry; the BlueROV2 Basic ESCs have none): each
  # thruster's shaft speed, from its actual thrust (thrust ~ rpm^2), for the stack's thruster health monitor.
  esc: {enabled: true, rate_hz: 10, noise_rpm: 20, rpm_at_max_thrust: 3500}

# The camera renderer: frame rate, latency, coastal water (backscatter, forward scatter), the
# vehicle's lamps at depth, blur and the image sensor's noise.
camera_sim:
  rate_hz: 20
  latency_s: 0.07
  processing_delay_s: 0.03
  water: {type: coastal, backscatter: 0.08}
  lighting: {ambient: 0.7, lamp_power: 0.6, lamp_beam_sigma_deg: 35}
  blur: {defocus_sigma_px: 0.5, forward_scatter_sigma_px: 2.0, forward_scatter_per_m: 0.1, exposure_s: 0.01}
  sensor: {vignetting_exponent: 2.0, gain_e_per_dn: 4.0, read_noise_dn: 2.0}

# The honest twin (issue 15; sim/perturbation.hpp, perturbation_sensing.hpp,
# perturbation_actuation.hpp, docs/simulator.md):
# per seed, this world's TRUTH is drawn from these distributions, while the onboard stack keeps its
# nominal calibration, printed tag sizes, surveyed reference tag and installation. Off for now
# (enabled: false: the design values above are the truth, as before); `netpen run|survey|campaign|
# experiment --perturbations all` (or a list: camera, tags.scale, ...) switches it on for a run.
# Every sigma is of a zero-mean normal; none is fitted to the paper's table. Sources:
perturbations:
  enabled: false
  sensing:
    camera:
      # A calibration's residual: focal length 0.3 % (1.1 px at f = 381 px), principal point 2 px.
      # The scale of the bias and uncertainty of checkerboard/AprilTag calibrations (Hagemann et al.,
      # "Inferring bias and uncertainty in camera calibration", IJCV 130, 2022) and of in-water
      # calibrations (Shortis, "Calibration techniques for accurate measurements by underwater camera
      # systems", Sensors 15(12), 2015); an assumption at that scale, not a figure from either.
      intrinsics: {focal_sigma_rel: 0.003, principal_point_sigma_px: 2.0}
      distortion: {k1_sigma: 0.01, k2_sigma: 0.005, tangential_sigma: 0.0005}   # same sources, same caveat
      # The installation's camera0 is a hand/CAD measurement: 2 mm and 0.5 deg per axis (assumption).
      mount: {position_sigma_m: 0.002, rotation_sigma_deg: 0.5}
      # A flat acrylic port: n_water 1.333 (fresh water), n_port 1.49 (PMMA); the lens 10 mm behind a
      # 6 mm port (assumptions: a flat end cap; the stock BlueROV2 camera sits behind a dome). The
      # pinhole model is only an approximation of it (Treibitz et al., "Flat refractive geometry",
      # IEEE TPAMI 34(1), 2012); docs/camera-sim.md gives the residual. The renderer's single
      # viewpoint is exact at reference_range_m (the stand-off, where a crew would calibrate).
      refraction: {n_water: 1.333, n_port: 1.49, port_distance_m: 0.01, port_thickness_m: 0.006, reference_range_m: 0.5}
      # Rolling shutter: a sensor read out over about one frame time at 30 fps (row time =
      # 1 / (fps * rows), Luxonis "Shutter type" notes); the BlueROV2 low-light camera is a rolling
      # shutter CMOS (assumption: 30 ms).
      rolling_shutter: {readout_s: 0.03}
      # The stamp the stack is told: the host's latency error (10 ms per seed) and transport jitter
      # (3 ms per frame); assumptions for a USB/GStreamer chain stamped on arrival.
      timing: {stamp_offset_sigma_s: 0.01, stamp_jitter_s: 0.003}
    tags:
      # Office printers scale a page by a few tenths of a percent (assumption; the usual advice is to
      # measure the printed tag, AprilTag and Kalibr documentation): 0.3 % common, 0.1 % per sheet.
      scale: {common_sigma_rel: 0.003, per_tag_sigma_rel: 0.001}
      # Tags tied to the net by hand: 5 mm along the net, 2 mm off it, 1 deg about the normal, and 2 deg
      # of tilt from the twine's sag (assumptions).
      placement: {in_plane_sigma_m: 0.005, normal_sigma_m: 0.002, rotation_sigma_deg: 1.0}
      flatness: {tilt_sigma_deg: 2.0}
    imu:
      # MPU-6000 datasheet (PS-MPU-6000A-00 rev 3.4, sec. 6.1-6.2): cross-axis sensitivity +-2 %
      # (~1.1 deg), scale-factor tolerance +-3 %; here 1-sigma 0.5 deg of axis misalignment (board and
      # frame), gyro scale 1 % (not calibrated by ArduSub), accel scale 0.5 % (left after the
      # accelerometer calibration).
      misalignment: {sigma_deg: 0.5}
      scale: {gyro_sigma_rel: 0.01, accel_sigma_rel: 0.005}
    depth:
      # Bar30 (MS5837-30BA datasheet): 0.2 mbar resolution at OSR 8192, "water depth resolution of
      # 2 mm": quantised to 2 mm with 2 mm white noise. The offset left after ArduSub zeroes it at the
      # surface (5 mm) and the drift as the sensor takes the water's temperature (1e-5 m/s, 6 mm in
      # 10 min) are assumptions.
      offset: {sigma_m: 0.005}
      drift: {sigma_m_per_s: 1.0e-5}
      quantisation: {resolution_m: 0.002, noise_m: 0.002}
  actuation:
    thrusters:
      # thrusters.deadband: each ESC's zero-thrust band, neutral +- d, d uniform per ESC. 25 us is the
      # Blue Robotics Basic ESC's specified signal deadband (+-25 us around 1500 us, Basic ESC
      # technical details); the 16 V table here is zero over 1472-1528 us (+-28 us), and a widely used
      # fit to Blue Robotics' 12 V data takes 1461-1539 us (+-39 us; third-party code, not checked
      # against the sheet). The range spans the specification to that widest reported band.
      deadband_half_width_us: [25, 39]
      # thrusters.scale: each unit's static thrust relative to the published table, uniform in
      # +-10 % (issue 15's figure; Blue Robotics publishes one unit's bollard data, no unit spread,
      # so this is an assumption of the spread, not a measurement).
      scale: [0.9, 1.1]
      # thrusters.lag: the spin-up time constant, one per run, uniform over half to twice the vehicle
      # file's 0.1 s (itself an assumption: Blue Robotics does not publish it). A user measured
      # ~110 +- 10 ms from a 1500 -> 1700 us step to the ESC's output changing
      # (discuss.bluerobotics.com/t/response-time-and-minimum-rotation-speed-for-t200-with-basic-esc/11112),
      # inside this range.
      time_constant_s: [0.05, 0.2]
    # battery.sag: the supply falls linearly from start_V to end_V over duration_s (then holds). A
    # 4S Li-ion pack (Blue Robotics Lithium-ion Battery 14.8 V 18 Ah) is 16.8 V full and 14.8 V
    # nominal; the run starts at 16 V (issue 15's figure, and the highest T200 table held here, so
    # nothing is extrapolated) and ends at the nominal voltage. A run sees the whole span, compressed into
    # 3000 s so that one run shows both ends. The thrust is interpolated in voltage between
    # the vehicle file's 16 V table and the 14 V table below (Blue Robotics, T200 Public Performance
    # Data 10-20 V, September 2019). The onboard allocator keeps its 16 V table.
    battery:
      start_V: 16.0
      end_V: 14.8
      duration_s: 3000
      # 14 V: the full-stick points are the published 14 V figures (+4.53 / -3.52 kgf at 1900 / 1100 us);
      # the points between are the 16 V table scaled by those 14 V / 16 V ratios (0.863 forward, 0.865
      # reverse), as the 14 V sheet's own intermediate points were not at hand. Replace them with the
      # sheet's values when it is.
      low_table:
        voltage_V: 14.0
        pwm_us:     [1100, 1200, 1300, 1400, 1472, 1528, 1600, 1700, 1800, 1900]
        thrust_kgf: [-3.52, -2.344, -1.245, -0.415, 0.0, 0.0, 0.518, 1.570, 2.951, 4.53]
    plant:
      # plant.hydrodynamics: the true added mass and damping from von Benzon et al. 2022 (the onboard
      # nominal model, and the design vehicle above, are Wu 2018). von Benzon et al. identified them
      # on a BlueROV2 Heavy; no standard-BlueROV2 set of theirs was found, so this stands in for
      # "another published set" (docs/simulator.md).
      hydrodynamics: vehicles/bluerov2-heavy-vonbenzon2022.yaml
      # plant.free_surface: buoyancy falls with the hull's submerged fraction; 0.254 m is the
      # BlueROV2's height (Blue Robotics, BlueROV2 technical details: 457 x 338 x 254 mm).
      free_surface: {hull_height_m: 0.254}
    water:
      # water.slosh_force: a sea cage has no tank slosh (disturbances: has none), so this changes nothing here.
      slosh_force: false
