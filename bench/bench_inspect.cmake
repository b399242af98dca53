# The net inspector per frame (inspect engineer); frames from sim::CameraRenderer (read-only use).
netpen_add_bench(bench_inspect SOURCES bench_inspect.cpp DEPS netpen::inspect netpen::sim netpen::io)
