# TagSLAM projects (issue 16): the largest shared regression cases (test_2: 1,889 frames, 2 cameras;
# test_7: 4 cameras) read and built as `netpen tagslam-compare` does, and a synthetic survey the size
# of the held-back 16k-frame run (16,000 frames, 2 cameras, 55 tags) with the TagSLAM configuration.
netpen_add_bench(bench_tagslam SOURCES bench_tagslam.cpp DEPS netpen::tagslam netpen::mapping)
target_include_directories(bench_tagslam PRIVATE ${NETPEN_SOURCE_DIR}/tests/mapping)
target_compile_definitions(bench_tagslam PRIVATE NETPEN_SHARED_DIR="${NETPEN_SOURCE_DIR}/../shared")
