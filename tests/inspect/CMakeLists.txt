netpen_add_test(test_inspect_net_inspector SOURCES test_net_inspector.cpp DEPS netpen::inspect)
# The per-image figure on rendered frames (docs/inspection.md); not a test, run by hand.
add_executable(eval_inspect_renders eval_renders.cpp)
target_link_libraries(eval_inspect_renders PRIVATE netpen::inspect netpen::sim netpen_options)
# The inspector on rendered frames (truth projected through the true camera; needs sim).
netpen_add_test(test_inspect_renders SOURCES test_inspect_renders.cpp DEPS netpen::inspect netpen::sim)
