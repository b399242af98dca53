netpen_add_bench(bench_sil SOURCES bench_sil.cpp DEPS netpen::mission)
