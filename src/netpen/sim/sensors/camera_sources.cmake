# The simulated camera (see camera_renderer.hpp). Paths are relative to src/netpen/sim.
set(NETPEN_SIM_CAMERA_SOURCES
  sensors/camera_sim_params.cpp
  sensors/camera_renderer.cpp)
# The per-pixel kernels select between results branch-free; GCC only vectorises those selects when it
# may assume that float division does not trap, and a square root only when it need not set errno (the
# sensor's shot noise). Neither changes a value (unlike -ffast-math).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(sensors/camera_renderer.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-fno-math-errno")
endif()
