# For each module in MODULES: layering_probe_<m>_ok must build, layering_probe_<m>_sim must fail
# because netpen/sim/world.hpp cannot be found (any other failure is a failure of this test).
foreach(m ${MODULES})
  execute_process(COMMAND ${CMAKE_COMMAND} --build ${BUILD_DIR} --target layering_probe_${m}_ok
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "layering probe ${m}_ok (includes only its own header) did not build:\n${out}\n${err}")
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} --build ${BUILD_DIR} --target layering_probe_${m}_sim
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc EQUAL 0)
    message(FATAL_ERROR "layering broken: module ${m} can include netpen/sim/world.hpp")
  endif()
  if(NOT "${out}${err}" MATCHES "netpen/sim/world.hpp: No such file or directory")
    message(FATAL_ERROR "layering probe ${m}_sim failed for another reason than the unreachable sim header:\n${out}\n${err}")
  endif()
  message(STATUS "${m}: a sim/ header is unreachable (compiler: netpen/sim/world.hpp: No such file or directory)")
endforeach()
