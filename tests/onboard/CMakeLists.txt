netpen_add_test(test_onboard_navigation_stack SOURCES test_navigation_stack.cpp DEPS netpen::onboard)
netpen_add_test(test_onboard_sensor_health SOURCES test_sensor_health.cpp DEPS netpen::onboard)
