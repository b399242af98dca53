netpen_add_test(test_mission_metrics SOURCES test_metrics.cpp DEPS netpen::mission)
netpen_add_test(test_mission_scenarios SOURCES test_scenarios.cpp DEPS netpen::mission)
netpen_add_test(test_mission_truth_frames SOURCES test_truth_frames.cpp DEPS netpen::mission)
netpen_add_test(test_mission_flight_score SOURCES test_flight_score.cpp DEPS netpen::mission)
