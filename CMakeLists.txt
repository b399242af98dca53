cmake_minimum_required(VERSION 3.25)
project(netpen VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(NETPEN_WERROR "Treat warnings as errors" OFF)
option(NETPEN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(NETPEN_BUILD_TESTS "Build the test suite" ON)
option(NETPEN_BUILD_BENCH "Build the benchmarks" ON)
option(NETPEN_FUZZ "Build the libFuzzer targets in fuzz/ (clang; instruments every netpen library)" OFF)
option(NETPEN_TSAN "Build with ThreadSanitizer" OFF)

# Project-wide warning and sanitizer flags live on one interface target that every netpen target links.
add_library(netpen_options INTERFACE)
target_compile_options(netpen_options INTERFACE -Wall -Wextra -Wpedantic)
# GCC 12 reports a false -Wrestrict inside libstdc++'s std::string operator+ at -O2/-O3
# (GCC bug 105329); it is not in netpen's code, so it is silenced rather than let break -Werror.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(netpen_options INTERFACE -Wno-restrict)
endif()
if(NETPEN_WERROR)
  target_compile_options(netpen_options INTERFACE -Werror)
endif()
if(NETPEN_SANITIZE)
  target_compile_options(netpen_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(netpen_options INTERFACE -fsanitize=address,undefined)
endif()
if(NETPEN_TSAN)
  if(NETPEN_SANITIZE OR NETPEN_FUZZ)
    message(FATAL_ERROR "NETPEN_TSAN cannot be combined with NETPEN_SANITIZE or NETPEN_FUZZ")
  endif()
  target_compile_options(netpen_options INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(netpen_options INTERFACE -fsanitize=thread)
endif()
if(NETPEN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "NETPEN_FUZZ needs clang (libFuzzer): cmake --preset fuzz")
  endif()
  # Every library gets libFuzzer's coverage instrumentation and ASan + UBSan; only the fuzz targets
  # link libFuzzer's main (fuzz/CMakeLists.txt).
  target_compile_options(netpen_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(netpen_options INTERFACE -fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
find_package(apriltag REQUIRED)
find_package(Ceres REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(POLYCLIPPING REQUIRED IMPORTED_TARGET polyclipping)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
# ROS 2 on the wire (src/netpen/dds): Debian's cyclonedds-dev 0.10, the line ROS 2 Humble and Jazzy pin.
find_package(CycloneDDS 0.10 REQUIRED)
find_package(Threads REQUIRED)

set(NETPEN_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(NETPEN_CONFIG_DIR ${CMAKE_CURRENT_SOURCE_DIR}/config)

# Include views: the layering, enforced by the compiler. Every module's headers are reachable only
# through a view folder that holds one link, build/include-views/NAME/netpen/NAME -> src/netpen/NAME,
# and a target's include path holds its own view and, through target_link_libraries, the views of
# the modules it links. So a module that includes the header of a module it does not link (onboard
# including a sim/ header, say) fails to compile: "netpen/sim/plant.hpp: No such file or directory".
# Relative includes that climb out of a module ("../sim/plant.hpp") would go around the views, so
# configuring fails on any.
set(NETPEN_VIEW_ROOT ${CMAKE_BINARY_DIR}/include-views)
function(netpen_include_view name out_var)
  set(view ${NETPEN_VIEW_ROOT}/${name})
  file(MAKE_DIRECTORY ${view}/netpen)
  if(NOT IS_SYMLINK ${view}/netpen/${name})
    file(CREATE_LINK ${NETPEN_SOURCE_DIR}/src/netpen/${name} ${view}/netpen/${name} SYMBOLIC)
  endif()
  file(GLOB_RECURSE module_files ${NETPEN_SOURCE_DIR}/src/netpen/${name}/*.hpp ${NETPEN_SOURCE_DIR}/src/netpen/${name}/*.cpp)
  foreach(f ${module_files})
    file(STRINGS ${f} climbing REGEX "^[ \t]*#[ \t]*include[ \t]*\"\\.\\./")
    if(climbing)
      message(FATAL_ERROR "${f}: an include climbs out of its module (${climbing}); include \"netpen/MODULE/...\" and link the module")
    endif()
  endforeach()
  set(${out_var} ${view} PARENT_SCOPE)
endfunction()

# netpen_add_library(NAME SOURCES ... DEPS ...): one library target per folder under src/netpen.
function(netpen_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  netpen_include_view(${name} view)
  if(ARG_SOURCES)
    add_library(netpen_${name} ${ARG_SOURCES})
    target_include_directories(netpen_${name} PUBLIC ${view})
    target_link_libraries(netpen_${name} PUBLIC ${ARG_DEPS} PRIVATE netpen_options)
  else()  # a module with headers only
    add_library(netpen_${name} INTERFACE)
    target_include_directories(netpen_${name} INTERFACE ${view})
    target_link_libraries(netpen_${name} INTERFACE ${ARG_DEPS})
  endif()
  add_library(netpen::${name} ALIAS netpen_${name})
endfunction()

add_subdirectory(src/netpen/core)
add_subdirectory(src/netpen/io)
add_subdirectory(src/netpen/mcap)
add_subdirectory(src/netpen/ros2msg)
add_subdirectory(src/netpen/bag)
add_subdirectory(src/netpen/dds)
add_subdirectory(src/netpen/net)
add_subdirectory(src/netpen/mavlink)
add_subdirectory(src/netpen/dvl)
add_subdirectory(src/netpen/video)
add_subdirectory(src/netpen/model)
add_subdirectory(src/netpen/vision)
add_subdirectory(src/netpen/inspect)
add_subdirectory(src/netpen/sim)
add_subdirectory(src/netpen/mapping)
add_subdirectory(src/netpen/tagslam)
add_subdirectory(src/netpen/estimation)
add_subdirectory(src/netpen/planning)
add_subdirectory(src/netpen/findings)
add_subdirectory(src/netpen/control)
add_subdirectory(src/netpen/onboard)
add_subdirectory(src/netpen/rosbridge)
add_subdirectory(src/netpen/replay)
add_subdirectory(src/netpen/vehicle)
add_subdirectory(src/netpen/mission)
add_subdirectory(src/netpen/simvehicle)
add_subdirectory(src/netpen/campaign)
add_subdirectory(apps/netpen)

if(NETPEN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # netpen_add_test(NAME SOURCES ... DEPS ...): a GoogleTest executable registered with ctest.
  function(netpen_add_test name)
    # FIXTURES_SETUP / FIXTURES_REQUIRED: ctest fixtures (a test that makes a file others read; ctest
    # runs it first, also under -R). TEST_PREFIX: put before every discovered test name ("mavlink.").
    cmake_parse_arguments(ARG "" "FIXTURES_SETUP;FIXTURES_REQUIRED;TEST_PREFIX" "SOURCES;DEPS;LABELS;DEFINITIONS" ${ARGN})
    add_executable(${name} ${ARG_SOURCES})
    target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gmock GTest::gtest_main netpen_options)
    target_compile_definitions(${name} PRIVATE
      NETPEN_CONFIG_DIR="${NETPEN_CONFIG_DIR}"
      NETPEN_SHARED_DIR="${NETPEN_SOURCE_DIR}/../shared"
      NETPEN_BINARY="$<TARGET_FILE:netpen>" ${ARG_DEFINITIONS})
    set(fixture_props "")
    if(ARG_FIXTURES_SETUP)
      list(APPEND fixture_props FIXTURES_SETUP ${ARG_FIXTURES_SETUP})
    endif()
    if(ARG_FIXTURES_REQUIRED)
      list(APPEND fixture_props FIXTURES_REQUIRED ${ARG_FIXTURES_REQUIRED})
    endif()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${ARG_TEST_PREFIX}"
      PROPERTIES LABELS "${ARG_LABELS}" ${fixture_props})
  endfunction()
  add_subdirectory(tests)
endif()

if(NETPEN_FUZZ OR NETPEN_BUILD_TESTS)
  add_subdirectory(fuzz)  # libFuzzer targets, or (with the tests) their corpus replays
endif()

if(NETPEN_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
