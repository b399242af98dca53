netpen_add_test(test_findings SOURCES test_placement.cpp test_merging.cpp test_coverage.cpp test_params_output.cpp
  DEPS netpen::findings)
