# The simulated camera (see camera_renderer.hpp). Paths are relative to src/netpen/sim.
set(NETPEN_SIM_CAMERA_SOURCES
  sensors/camera_sim_params.cpp
  sensors/camera_renderer.cpp)
