# Google Benchmark programs, one per hot path. Each bench_NAME.cmake beside this file declares its
# program with netpen_add_bench().
function(netpen_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark netpen_options)
  target_compile_definitions(${name} PRIVATE NETPEN_CONFIG_DIR="${NETPEN_CONFIG_DIR}")
endfunction()
file(GLOB NETPEN_BENCH_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f ${NETPEN_BENCH_FILES})
  include(${f})
endforeach()
