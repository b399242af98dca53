# Map-based localizer: one frame with 4 visible tags (target <= 0.5 ms per frame, issue 4).
netpen_add_bench(bench_localizer SOURCES bench_localizer.cpp DEPS netpen::mapping)
target_include_directories(bench_localizer PRIVATE ${NETPEN_SOURCE_DIR}/tests/mapping)
