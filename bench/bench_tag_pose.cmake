netpen_add_bench(bench_tag_pose SOURCES bench_tag_pose.cpp DEPS netpen::vision netpen::core)
