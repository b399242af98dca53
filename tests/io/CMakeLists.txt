netpen_add_test(test_io SOURCES test_yaml_node.cpp test_files.cpp test_world_io.cpp test_installation.cpp DEPS netpen::io)
