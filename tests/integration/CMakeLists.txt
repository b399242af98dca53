netpen_add_test(test_integration_tank_line SOURCES test_tank_line.cpp DEPS netpen::mission LABELS integration)
