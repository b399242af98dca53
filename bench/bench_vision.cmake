netpen_add_bench(bench_vision SOURCES bench_vision.cpp DEPS netpen::sim netpen::vision netpen::io)
netpen_add_bench(sweep_vision SOURCES sweep_vision.cpp DEPS netpen::sim netpen::vision netpen::io)
