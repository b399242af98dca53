# vehicle: netpen's companion runtime on a live ArduSub (MAVLink): the link configuration, the clock
# sync, the sensor adapter, the wrench -> MANUAL_CONTROL / RC override mappers, the command
# sequencer, the link failsafe and VehicleRuntime that ties them to the onboard stack. Onboard-side:
# never links sim. No I/O here (apps/netpen/cmd_vehicle.cpp does the sockets).
netpen_add_library(vehicle
  SOURCES link_config.cpp clock_sync.cpp sensor_adapter.cpp wrench_mapper.cpp events.cpp command_sequencer.cpp
          link_failsafe.cpp vehicle_runtime.cpp
  DEPS netpen::onboard netpen::mavlink netpen::model netpen::io netpen::core)
