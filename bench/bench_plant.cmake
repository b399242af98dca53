netpen_add_bench(bench_plant SOURCES bench_plant.cpp DEPS netpen::sim)
