netpen_add_bench(bench_planning SOURCES bench_planning.cpp DEPS netpen::planning)
