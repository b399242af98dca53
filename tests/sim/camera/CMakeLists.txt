netpen_add_test(test_sim_camera_renderer
  SOURCES test_camera_renderer.cpp test_camera_renderer_fast_paths.cpp test_camera_sim_params.cpp
  DEPS netpen::sim netpen::vision)
# The renderer's bytes, pinned by hash (see the file).
netpen_add_test(test_sim_camera_golden SOURCES test_camera_render_golden.cpp DEPS netpen::sim)
