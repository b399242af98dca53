netpen_add_test(test_io SOURCES test_yaml_node.cpp test_files.cpp DEPS netpen::io)
