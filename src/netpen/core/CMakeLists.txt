# core: header-only types shared by every module.
netpen_add_library(core DEPS Eigen3::Eigen)
