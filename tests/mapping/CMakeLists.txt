netpen_add_test(test_mapping_tag_map SOURCES test_tag_map.cpp DEPS netpen::mapping)
netpen_add_test(test_mapping_recording SOURCES test_recording.cpp DEPS netpen::mapping)
netpen_add_test(test_mapping_localizer SOURCES test_localizer.cpp DEPS netpen::mapping)
netpen_add_test(test_mapping_map_builder SOURCES test_map_builder.cpp DEPS netpen::mapping)
