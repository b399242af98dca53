netpen_add_test(test_mission_metrics SOURCES test_metrics.cpp DEPS netpen::mission)
