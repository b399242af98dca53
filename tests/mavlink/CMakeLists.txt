# The MAVLink codec and links. Everything here carries "mavlink" in its ctest name (ctest -R mavlink).
netpen_add_test(test_mavlink SOURCES test_codec.cpp test_parser.cpp test_url.cpp DEPS netpen::mavlink netpen::net
  TEST_PREFIX mavlink. LABELS mavlink)

# Against the XML definitions in ../shared/testdata/mavlink (skips when absent), read with tinyxml2.
find_package(PkgConfig REQUIRED)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)
netpen_add_test(test_mavlink_xml SOURCES test_xml.cpp DEPS netpen::mavlink PkgConfig::TINYXML2
  TEST_PREFIX mavlink. LABELS mavlink)

# The link endpoints, inside a network namespace of the test's own with only loopback (in_netns.sh).
# Not discovered per test: the whole binary runs in one namespace.
add_executable(test_mavlink_link test_link.cpp)
target_link_libraries(test_mavlink_link PRIVATE netpen::mavlink netpen::net GTest::gtest GTest::gtest_main netpen_options)
target_compile_definitions(test_mavlink_link PRIVATE NETPEN_BINARY="$<TARGET_FILE:netpen>")  # mavlink-inspect
add_test(NAME mavlink.link_loopback_netns COMMAND sh ${NETPEN_SOURCE_DIR}/tests/common/in_netns.sh $<TARGET_FILE:test_mavlink_link>)
set_tests_properties(mavlink.link_loopback_netns PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 LABELS mavlink)

# Against node-mavlink (tests/interop), both directions.
add_executable(mavlink_interop_tool interop_tool.cpp)
target_link_libraries(mavlink_interop_tool PRIVATE netpen::mavlink nlohmann_json::nlohmann_json netpen_options)
foreach(direction netpen-to-node node-to-netpen)
  add_test(NAME mavlink.interop.${direction}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/interop.sh ${direction} $<TARGET_FILE:mavlink_interop_tool>
            ${NETPEN_SOURCE_DIR}/tests/interop ${CMAKE_CURRENT_BINARY_DIR}/interop)
  set_tests_properties(mavlink.interop.${direction} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 LABELS mavlink)
endforeach()
