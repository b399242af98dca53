# Map builder: a synthetic 15,000-frame survey of 57 tags (target <= 20 s, issue 4).
netpen_add_bench(bench_map_builder SOURCES bench_map_builder.cpp DEPS netpen::mapping)
target_include_directories(bench_map_builder PRIVATE ${NETPEN_SOURCE_DIR}/tests/mapping)
