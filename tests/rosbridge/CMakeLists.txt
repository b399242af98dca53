netpen_add_test(test_rosbridge SOURCES test_conversions.cpp test_run_log.cpp test_topic_sink.cpp DEPS netpen::rosbridge)
