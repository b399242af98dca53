# The DVL protocol and its TCP client. Everything here carries "dvl" in its ctest name (ctest -R dvl).
netpen_add_test(test_dvl SOURCES test_protocol.cpp DEPS netpen::dvl TEST_PREFIX dvl. LABELS dvl)

# DvlClient and ReportServer over loopback, inside a network namespace of the test's own with only
# loopback (tests/common/in_netns.sh; exit 77, skipped, where unshare -n is refused: not root).
add_executable(test_dvl_client test_client.cpp)
target_link_libraries(test_dvl_client PRIVATE netpen::dvl GTest::gtest GTest::gtest_main netpen_options)
target_compile_definitions(test_dvl_client PRIVATE NETPEN_BINARY="$<TARGET_FILE:netpen>")  # dvl-inspect
add_test(NAME dvl.client_loopback_netns
  COMMAND sh ${NETPEN_SOURCE_DIR}/tests/common/in_netns.sh $<TARGET_FILE:test_dvl_client>)
set_tests_properties(dvl.client_loopback_netns PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 LABELS dvl)
