# End-to-end checks of the `netpen` command line: they run the real binary (NETPEN_BINARY).
netpen_add_test(test_apps_cli SOURCES test_cli.cpp DEPS netpen::mission netpen::mapping nlohmann_json::nlohmann_json)
# The red-team findings of issue 19, end to end (real binary; the signal tests fly short runs).
netpen_add_test(test_apps_redteam SOURCES test_redteam.cpp DEPS nlohmann_json::nlohmann_json)
# Seeded fuzz of the config loaders and the command line through the real binary (bounded: 240
# cases or 50 s; NETPEN_FUZZ_CASES / NETPEN_FUZZ_SECONDS / NETPEN_FUZZ_SEED override).
netpen_add_test(test_apps_fuzz SOURCES fuzz_cli.cpp)
# `netpen report` and its page in headless Chromium, offline (unshare -n; skipped without chromium or root).
netpen_add_test(test_apps_report SOURCES test_report.cpp DEPS netpen::findings nlohmann_json::nlohmann_json)
add_dependencies(test_apps_report netpen)
# `netpen inspect` end to end (real binary, synthetic net frames).
netpen_add_test(test_apps_inspect_cli SOURCES test_inspect_cli.cpp DEPS netpen::core nlohmann_json::nlohmann_json ${OpenCV_LIBS})
target_include_directories(test_apps_inspect_cli PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(test_apps_inspect_cli netpen)
