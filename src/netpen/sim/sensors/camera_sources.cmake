# The simulated camera (see camera_renderer.hpp; its four stages are in sensors/internal/). Paths are
# relative to src/netpen/sim.
set(NETPEN_SIM_CAMERA_RENDERER_SOURCES
  sensors/camera_renderer.cpp
  sensors/flat_port.cpp
  sensors/internal/lens_rays.cpp
  sensors/internal/scene.cpp
  sensors/internal/scene_views.cpp
  sensors/internal/scene_kernels.cpp
  sensors/internal/net_damage_kernel.cpp
  sensors/internal/background.cpp
  sensors/internal/medium.cpp
  sensors/internal/optics.cpp
  sensors/internal/sensor.cpp)
set(NETPEN_SIM_CAMERA_SOURCES
  sensors/camera_sim_params.cpp
  ${NETPEN_SIM_CAMERA_RENDERER_SOURCES})
# The per-pixel kernels select between results branch-free; GCC only vectorises those selects when it
# may assume that float division does not trap, and a square root only when it need not set errno (the
# sensor's shot noise). Neither changes a value (unlike -ffast-math).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(${NETPEN_SIM_CAMERA_RENDERER_SOURCES}
    PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-fno-math-errno")
endif()
