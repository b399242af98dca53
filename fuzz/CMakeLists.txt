# Fuzz targets (docs/fuzzing.md): one per reader, fuzz_NAME.cpp defining LLVMFuzzerTestOneInput, its
# seed corpus (and every input that once crashed it) in corpus/NAME/, a dictionary NAME.dict where one
# helps.
#  - NETPEN_FUZZ (`cmake --preset fuzz`, clang): libFuzzer executables fuzz_NAME (`make fuzz-smoke`,
#    long runs as docs/fuzzing.md says).
#  - the normal build with tests: fuzz_replay_NAME, the same target with replay_main.cpp, and a ctest
#    fuzz.replay.NAME (label fuzz) that runs it over corpus/NAME, so `make test` and `make asan` replay
#    every corpus input.
set(NETPEN_FUZZ_TARGETS "")
function(netpen_add_fuzzer name)
  cmake_parse_arguments(ARG "" "SMOKE_RUNS" "DEPS" ${ARGN})
  if(NETPEN_FUZZ)
    set(exe fuzz_${name})
    add_executable(${exe} fuzz_${name}.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(exe fuzz_replay_${name})
    add_executable(${exe} fuzz_${name}.cpp replay_main.cpp)
    add_test(NAME fuzz.replay.${name} COMMAND ${exe} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz.replay.${name} PROPERTIES LABELS fuzz)
    # The fuzz smoke of `make test`: SMOKE_RUNS mutated inputs (a few seconds), a fixed seed.
    set(dict_args "")
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.dict)
      set(dict_args --dict ${CMAKE_CURRENT_SOURCE_DIR}/${name}.dict)
    endif()
    add_test(NAME fuzz.smoke.${name}
             COMMAND ${exe} --mutate ${ARG_SMOKE_RUNS} --seed 1 ${dict_args} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(fuzz.smoke.${name} PROPERTIES LABELS fuzz TIMEOUT 300)
  endif()
  target_link_libraries(${exe} PRIVATE ${ARG_DEPS} netpen_options)
  target_compile_definitions(${exe} PRIVATE NETPEN_CONFIG_DIR="${NETPEN_CONFIG_DIR}")
  list(APPEND NETPEN_FUZZ_TARGETS ${exe})
  set(NETPEN_FUZZ_TARGETS ${NETPEN_FUZZ_TARGETS} PARENT_SCOPE)
endfunction()

netpen_add_fuzzer(ekf_params SMOKE_RUNS 10000 DEPS netpen::estimation netpen::io)
netpen_add_fuzzer(scenario SMOKE_RUNS 1000 DEPS netpen::mission)
netpen_add_fuzzer(tag_map SMOKE_RUNS 20000 DEPS netpen::mapping netpen::io)
netpen_add_fuzzer(recording SMOKE_RUNS 5000 DEPS netpen::mapping)
netpen_add_fuzzer(mcap SMOKE_RUNS 20000 DEPS netpen::mcap)
netpen_add_fuzzer(mavlink SMOKE_RUNS 50000 DEPS netpen::mavlink)
netpen_add_fuzzer(dvl SMOKE_RUNS 20000 DEPS netpen::dvl)
netpen_add_fuzzer(ros1_bag SMOKE_RUNS 20000 DEPS netpen::bag)

add_custom_target(fuzzers DEPENDS ${NETPEN_FUZZ_TARGETS})
