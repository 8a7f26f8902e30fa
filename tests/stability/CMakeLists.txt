# Stability at the extremes (issue 7). Three labels:
#  - unit: the fixed-point extremes, RTL against HLS (seconds; also run under
#    the sanitizers);
#  - stability-fast: one cell per axis end (about 2 minutes), part of the
#    default test preset that CI runs;
#  - stability-full: the whole matrix, the one-hour run and the long neural
#    runs, left out of the default preset and run by `make stability`
#    (ctest --preset stability). Results: docs/tradeoffs.md.
add_library(lockworm_stability_cell STATIC stability_cell.cpp)
target_include_directories(lockworm_stability_cell PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(lockworm_stability_cell PUBLIC lockworm_physics PRIVATE lockworm_warnings)

add_executable(test_stability test_stability.cpp test_neural_stability.cpp)
target_link_libraries(test_stability PRIVATE lockworm_stability_cell lockworm_bridge lockworm_run GTest::gtest_main
                      lockworm_warnings)
target_compile_definitions(test_stability PRIVATE LOCKWORM_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/scene"
                                                   LOCKWORM_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
gtest_discover_tests(test_stability TEST_FILTER "*Fast*" PROPERTIES LABELS "stability-fast;system"
                     DISCOVERY_TIMEOUT 60)
gtest_discover_tests(test_stability TEST_FILTER "*Full*" PROPERTIES LABELS "stability-full" TIMEOUT 3600
                     DISCOVERY_TIMEOUT 60)

add_executable(test_fixed_point_extremes test_fixed_point_extremes.cpp)
target_link_libraries(test_fixed_point_extremes PRIVATE lockworm_engine GTest::gtest_main
                      lockworm_warnings)
gtest_discover_tests(test_fixed_point_extremes PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)

# `lockworm bench tradeoffs --quick` end to end (about 15 s).
add_test(NAME cli_bench_tradeoffs
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tradeoffs_test.sh $<TARGET_FILE:lockworm> ${PROJECT_SOURCE_DIR}/scenes)
set_tests_properties(cli_bench_tradeoffs PROPERTIES LABELS "system")
