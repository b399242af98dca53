netpen_add_test(test_vision_camera_model SOURCES test_camera_model.cpp DEPS netpen::vision)
netpen_add_test(test_vision_tag_detector SOURCES test_tag_detector.cpp DEPS netpen::vision)
netpen_add_test(test_vision_tag_pose SOURCES test_tag_pose.cpp DEPS netpen::vision)
netpen_add_test(test_vision_roi_tracking SOURCES test_roi_tracking.cpp DEPS netpen::vision)
netpen_add_test(test_vision_subpixel_refine SOURCES test_subpixel_refine.cpp DEPS netpen::vision)
netpen_add_test(test_vision_apriltag_photos SOURCES test_apriltag_photos.cpp DEPS netpen::vision)
# Runs the real `netpen detect`, so it needs the binary built first.
netpen_add_test(test_vision_detect_cli SOURCES test_detect_cli.cpp DEPS netpen::vision)
add_dependencies(test_vision_detect_cli netpen)
