netpen_add_test(test_core SOURCES test_pose.cpp test_frames.cpp test_net_frame.cpp DEPS netpen::core)
