netpen_add_test(test_core SOURCES test_pose.cpp test_frames.cpp DEPS netpen::core)
