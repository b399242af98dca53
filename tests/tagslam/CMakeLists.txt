netpen_add_test(test_tagslam SOURCES test_tagslam.cpp DEPS netpen::tagslam)
