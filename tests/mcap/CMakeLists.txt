netpen_add_test(test_mcap SOURCES test_mcap.cpp test_mcap_bad_input.cpp DEPS netpen::mcap)
