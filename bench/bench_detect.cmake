# TagDetector per-frame time (vision engineer). The synthetic scene comes from the vision tests'
# reference renderer (header-only).
netpen_add_bench(bench_detect SOURCES bench_detect.cpp DEPS netpen::vision)
target_include_directories(bench_detect PRIVATE ${NETPEN_SOURCE_DIR}/tests/vision)
