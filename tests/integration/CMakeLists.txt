# The survey and the map are made once (the fixture) and shared by the closed-loop tests.
set(NETPEN_INTEGRATION_MAP "${CMAKE_CURRENT_BINARY_DIR}/tank-line-survey-map.yaml")
netpen_add_test(test_integration_survey_map SOURCES test_survey_map.cpp DEPS netpen::mission LABELS integration
  DEFINITIONS NETPEN_INTEGRATION_MAP="${NETPEN_INTEGRATION_MAP}" FIXTURES_SETUP tank_line_map)
netpen_add_test(test_integration_tank_line SOURCES test_tank_line.cpp DEPS netpen::mission LABELS integration
  DEFINITIONS NETPEN_INTEGRATION_MAP="${NETPEN_INTEGRATION_MAP}" FIXTURES_REQUIRED tank_line_map)
netpen_add_test(test_integration_replay SOURCES test_replay.cpp DEPS netpen::mission netpen::replay LABELS integration
  DEFINITIONS NETPEN_INTEGRATION_MAP="${NETPEN_INTEGRATION_MAP}" FIXTURES_REQUIRED tank_line_map)
netpen_add_test(test_integration_mcap_log SOURCES test_mcap_log.cpp DEPS netpen::mission LABELS integration
  DEFINITIONS NETPEN_INTEGRATION_MAP="${NETPEN_INTEGRATION_MAP}" NETPEN_INTEROP_DIR="${CMAKE_SOURCE_DIR}/tests/interop"
  FIXTURES_REQUIRED tank_line_map)
# The onboard stack over MAVLink bytes against the ArduSub stand-in, in one process (deterministic).
netpen_add_test(test_integration_vehicle_loop SOURCES test_vehicle_loop.cpp
  DEPS netpen::mission netpen::simvehicle netpen::vehicle LABELS integration
  DEFINITIONS NETPEN_INTEGRATION_MAP="${NETPEN_INTEGRATION_MAP}" FIXTURES_REQUIRED tank_line_map)
# netpen sim-vehicle and netpen vehicle as two processes over MAVLink/TCP, RTP H.264/UDP and the DVL's
# TCP, in real time, in a network namespace with only loopback (skips, 77, when not root): tank-line to
# Done, scored; then injected camera and link faults and the failsafe timeline (two_process.sh).
add_test(NAME integration.two_process_netns
  COMMAND sh ${NETPEN_SOURCE_DIR}/tests/common/in_netns.sh sh ${CMAKE_CURRENT_SOURCE_DIR}/two_process.sh
          $<TARGET_FILE:netpen> ${NETPEN_INTEGRATION_MAP} ${CMAKE_CURRENT_BINARY_DIR}/two-process)
set_tests_properties(integration.two_process_netns PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 400 LABELS integration
  FIXTURES_REQUIRED tank_line_map RUN_SERIAL TRUE)
# netpen campaign through the real binary on the fixture's map: run, resume, refuse, emit, failures.
netpen_add_test(test_integration_campaign SOURCES test_campaign.cpp DEPS netpen::io nlohmann_json::nlohmann_json
  LABELS integration DEFINITIONS NETPEN_INTEGRATION_MAP="${NETPEN_INTEGRATION_MAP}" FIXTURES_REQUIRED tank_line_map)
# Injected faults on short seeded tank-line runs (docs/faults.md).
netpen_add_test(test_integration_faults SOURCES test_faults.cpp DEPS netpen::mission LABELS integration
  DEFINITIONS NETPEN_INTEGRATION_MAP="${NETPEN_INTEGRATION_MAP}" FIXTURES_REQUIRED tank_line_map)
# The camera pipeline (two threads) against one thread, on the true map; `make tsan` runs it (label threads).
netpen_add_test(test_integration_pipeline SOURCES test_pipeline.cpp DEPS netpen::mission LABELS integration threads)
# The honest twin's sensing half through the binary: a perturbed run, and in-run survey + map, twice.
netpen_add_test(test_integration_twin_sensing SOURCES test_twin_sensing.cpp DEPS nlohmann_json::nlohmann_json
  LABELS integration)
# The honest twin's actuation half: the ardusub-rc path and the actuation perturbations (true map).
netpen_add_test(test_integration_twin_actuation SOURCES test_twin_actuation.cpp DEPS netpen::mission LABELS integration)
