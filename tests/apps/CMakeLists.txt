# End-to-end checks of the `netpen` command line: they run the real binary (NETPEN_BINARY).
netpen_add_test(test_apps_cli SOURCES test_cli.cpp DEPS netpen::mission netpen::mapping nlohmann_json::nlohmann_json)
