# The camera stream. Everything here carries "video" in its ctest name (ctest -R video).
# Sources that need no network: URLs, files, videotestsrc pipelines, pipelines that fail.
netpen_add_test(test_video SOURCES test_url.cpp test_sources.cpp DEPS netpen::video opencv_imgcodecs
  TEST_PREFIX video. LABELS video)

# The RTP H.264 round trip (RtpH264Sender -> CameraSource "udp:PORT") inside a network namespace of the
# test's own with only loopback (in_netns.sh). Not discovered per test: the whole binary runs in one
# namespace. The tags are detected with vision::TagDetector.
add_executable(test_video_stream test_stream.cpp)
target_link_libraries(test_video_stream PRIVATE netpen::video netpen::vision GTest::gtest GTest::gtest_main netpen_options)
add_test(NAME video.rtp_stream_netns COMMAND sh ${NETPEN_SOURCE_DIR}/tests/common/in_netns.sh $<TARGET_FILE:test_video_stream>)
set_tests_properties(video.rtp_stream_netns PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 LABELS video)
