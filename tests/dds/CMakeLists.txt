# The dds module (ctest -R dds). Names: plain unit tests. Loopback: two participants of one process
# through Cyclone DDS, inside a network namespace of the test's own with only loopback
# (tests/dds/in_netns.sh; exit 77, skipped, where unshare -n is refused: not root).
netpen_add_test(test_dds_names SOURCES test_names.cpp DEPS netpen::dds TEST_PREFIX dds. LABELS dds)

add_executable(test_dds_loopback test_loopback.cpp)
target_link_libraries(test_dds_loopback PRIVATE netpen::dds GTest::gtest GTest::gtest_main netpen_options)
target_compile_definitions(test_dds_loopback PRIVATE NETPEN_CONFIG_DIR="${NETPEN_CONFIG_DIR}")
add_test(NAME dds.loopback_netns COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/in_netns.sh $<TARGET_FILE:test_dds_loopback>)
set_tests_properties(dds.loopback_netns PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 LABELS dds)
