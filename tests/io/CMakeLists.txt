netpen_add_test(test_io SOURCES test_yaml_node.cpp test_files.cpp test_world_io.cpp DEPS netpen::io)
