netpen_add_test(test_inspect_net_inspector SOURCES test_net_inspector.cpp DEPS netpen::inspect)
