netpen_add_test(test_control_nfc SOURCES test_nfc.cpp DEPS netpen::control)
netpen_add_test(test_control_pid SOURCES test_pid.cpp DEPS netpen::control)
netpen_add_test(test_control_beyond SOURCES test_beyond.cpp DEPS netpen::control)
netpen_add_test(test_control_load SOURCES test_load.cpp DEPS netpen::control)
netpen_add_test(test_control_limiter SOURCES test_limiter.cpp DEPS netpen::control)

# Truth-plant evaluation (links sim; the control library itself never does).
add_library(netpen_control_tankline_eval STATIC tankline.cpp)
target_link_libraries(netpen_control_tankline_eval PUBLIC netpen::control netpen::sim PRIVATE netpen_options)
add_executable(control_tankline control_tankline.cpp)
target_link_libraries(control_tankline PRIVATE netpen_control_tankline_eval netpen_options)
target_compile_definitions(control_tankline PRIVATE NETPEN_CONFIG_DIR="${NETPEN_CONFIG_DIR}")
netpen_add_test(test_control_tankline SOURCES test_tankline.cpp DEPS netpen_control_tankline_eval)
