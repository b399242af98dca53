# core: header-only types shared by every module.
add_library(netpen_core INTERFACE)
add_library(netpen::core ALIAS netpen_core)
target_include_directories(netpen_core INTERFACE ${NETPEN_SOURCE_DIR}/src)
target_link_libraries(netpen_core INTERFACE Eigen3::Eigen)
