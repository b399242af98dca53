netpen_add_test(test_estimation_params SOURCES test_ekf_params.cpp DEPS netpen::estimation)
netpen_add_test(test_estimation_ekf SOURCES test_ekf.cpp test_ekf_recovery.cpp test_ring_buffer.cpp DEPS netpen::estimation)
netpen_add_test(test_estimation_alloc SOURCES test_no_allocation.cpp DEPS netpen::estimation)
netpen_add_test(test_estimation_consistency SOURCES test_consistency.cpp DEPS netpen::estimation)
