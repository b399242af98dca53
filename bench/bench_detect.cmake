# TagDetector per-frame time (vision engineer). The synthetic scene comes from the vision tests'
# reference renderer (header-only); the tank-line frames from sim::CameraRenderer (read-only use).
netpen_add_bench(bench_detect SOURCES bench_detect.cpp DEPS netpen::vision netpen::sim netpen::io)
target_include_directories(bench_detect PRIVATE ${NETPEN_SOURCE_DIR}/tests/vision)
