netpen_add_test(test_rosbridge SOURCES test_conversions.cpp test_run_log.cpp test_topic_sink.cpp DEPS netpen::rosbridge)

# RosLocalizer on rendered tag images (tests/common/rendered_stream.hpp: the simulator's renderer, which
# only test code may link next to the onboard side).
netpen_add_test(test_ros_localizer SOURCES test_ros_localizer.cpp DEPS netpen::rosbridge netpen::mission)
