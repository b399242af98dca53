# The layering, tested: for every onboard module, a probe that links the module and includes one of
# its own headers must compile, and the same probe including a sim/ header (world truth) must fail
# with the compiler's "No such file or directory" for that header. The probes are never part of the
# normal build (EXCLUDE_FROM_ALL); the test builds them. scripts/include-graph.sh --check also reads
# every #include in src/ and fails on an arrow from an onboard module to sim or mission.
set(NETPEN_ONBOARD_MODULES mcap ros2msg bag dds net mavlink dvl video vision inspect findings mapping tagslam estimation planning control onboard rosbridge replay vehicle)
set(probe_headers
  "mcap:netpen/mcap/writer.hpp"
  "ros2msg:netpen/ros2msg/messages.hpp"
  "bag:netpen/bag/bag_source.hpp"
  "dds:netpen/dds/endpoint.hpp"
  "net:netpen/net/link.hpp"
  "mavlink:netpen/mavlink/codec.hpp"
  "dvl:netpen/dvl/client.hpp"
  "video:netpen/video/camera_source.hpp"
  "vision:netpen/vision/camera_model.hpp"
  "inspect:netpen/inspect/inspection.hpp"
  "findings:netpen/findings/finding_mapper.hpp"
  "mapping:netpen/mapping/localizer.hpp"
  "tagslam:netpen/tagslam/run.hpp"
  "estimation:netpen/estimation/ekf.hpp"
  "planning:netpen/planning/mission.hpp"
  "control:netpen/control/controller.hpp"
  "onboard:netpen/onboard/navigation_stack.hpp"
  "rosbridge:netpen/rosbridge/run_log.hpp"
  "replay:netpen/replay/replay.hpp"
  "vehicle:netpen/vehicle/vehicle_runtime.hpp")
set(probe_targets "")
foreach(entry ${probe_headers})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 module)
  list(GET parts 1 header)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/probes)
  file(WRITE ${dir}/${module}_ok.cpp "#include \"${header}\"\nint netpen_probe_${module}_ok() { return 0; }\n")
  file(WRITE ${dir}/${module}_sim.cpp
       "#include \"${header}\"\n#include \"netpen/sim/world.hpp\"  // world truth: must not be reachable\nint netpen_probe_${module}_sim() { return 0; }\n")
  foreach(kind ok sim)
    add_library(layering_probe_${module}_${kind} OBJECT EXCLUDE_FROM_ALL ${dir}/${module}_${kind}.cpp)
    target_link_libraries(layering_probe_${module}_${kind} PRIVATE netpen::${module})
  endforeach()
  list(APPEND probe_targets ${module})
endforeach()
add_test(NAME layering.onboard_modules_cannot_include_sim
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} "-DMODULES=${probe_targets}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_probes.cmake)
set_tests_properties(layering.onboard_modules_cannot_include_sim PROPERTIES LABELS "layering" TIMEOUT 600)
add_test(NAME layering.include_graph
  COMMAND bash ${NETPEN_SOURCE_DIR}/scripts/include-graph.sh --check ${NETPEN_SOURCE_DIR}/src/netpen)
set_tests_properties(layering.include_graph PROPERTIES LABELS "layering")
