# The vehicle runtime's pure classes and VehicleRuntime against a scripted autopilot (no sockets).
netpen_add_test(test_vehicle
  SOURCES test_link_config.cpp test_clock_sync.cpp test_sensor_adapter.cpp test_wrench_mapper.cpp
          test_command_sequencer.cpp test_link_failsafe.cpp test_vehicle_runtime.cpp
  DEPS netpen::vehicle TEST_PREFIX vehicle. LABELS vehicle)
