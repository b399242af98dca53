# sim: truth plant, current, world, sensors. Never a dependency of an onboard module.
set(NETPEN_SIM_SOURCES
  plant.cpp faults.cpp ocean_current.cpp disturbances.cpp world.cpp net_damage.cpp sim_world.cpp sensors/nav_sensors.cpp
  perturbation.cpp perturbation_sensing.cpp perturbation_actuation.cpp
  autopilot/ardusub_params.cpp autopilot/ardusub_chain.cpp
)
# The camera renderer's sources are listed in sensors/camera_sources.cmake, which sets
# NETPEN_SIM_CAMERA_SOURCES (paths relative to this folder).
set(NETPEN_SIM_CAMERA_SOURCES)
include(${CMAKE_CURRENT_SOURCE_DIR}/sensors/camera_sources.cmake OPTIONAL)
netpen_add_library(sim
  SOURCES ${NETPEN_SIM_SOURCES} ${NETPEN_SIM_CAMERA_SOURCES}
  DEPS netpen::model netpen::vision netpen::io)
