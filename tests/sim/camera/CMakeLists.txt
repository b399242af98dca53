netpen_add_test(test_sim_camera_renderer
  SOURCES test_camera_renderer.cpp test_camera_renderer_fast_paths.cpp test_camera_sim_params.cpp
  DEPS netpen::sim netpen::vision)
# The renderer's bytes, pinned by hash (see the file).
netpen_add_test(test_sim_camera_golden SOURCES test_camera_render_golden.cpp DEPS netpen::sim)
# One program per stage of the renderer (src/netpen/sim/sensors/internal/).
netpen_add_test(test_sim_camera_scene SOURCES test_camera_scene.cpp DEPS netpen::sim)
netpen_add_test(test_sim_camera_medium SOURCES test_camera_medium.cpp DEPS netpen::sim)
netpen_add_test(test_sim_camera_optics SOURCES test_camera_optics.cpp DEPS netpen::sim)
netpen_add_test(test_sim_camera_sensor SOURCES test_camera_sensor.cpp DEPS netpen::sim)
