netpen_add_bench(bench_control SOURCES bench_control.cpp DEPS netpen::control)
