# One test program per sim component; a file not written yet is skipped so the tree always configures.
foreach(pair "plant:test_plant.cpp" "current:test_current_disturbances.cpp" "world:test_world.cpp"
             "sensors:test_nav_sensors.cpp" "faults:test_faults.cpp" "perturbation:test_perturbation.cpp"
             "twin_sensing:test_twin_sensing.cpp"
             "perturbation_actuation:test_perturbation_actuation.cpp"
             "ardusub_chain:test_ardusub_chain.cpp" "ardusub_mapping:test_ardusub_mapping.cpp"
             "net_damage:test_net_damage.cpp")
  string(REPLACE ":" ";" parts ${pair})
  list(GET parts 0 name)
  list(GET parts 1 src)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${src})
    netpen_add_test(test_sim_${name} SOURCES ${src} DEPS netpen::sim)
  endif()
endforeach()
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/camera/CMakeLists.txt)
  add_subdirectory(camera)
endif()
