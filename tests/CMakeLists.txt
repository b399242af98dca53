# One folder per module, mirroring src/netpen; each folder's CMakeLists registers its tests.
foreach(dir core io mcap ros2msg bag dds mavlink dvl video model sim vision inspect mapping tagslam estimation planning findings control onboard rosbridge mission simvehicle vehicle campaign apps integration layering)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
