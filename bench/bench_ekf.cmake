netpen_add_bench(bench_ekf SOURCES bench_ekf.cpp DEPS netpen::estimation)
