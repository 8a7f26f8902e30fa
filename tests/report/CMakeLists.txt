# The browser report (report/, web/).
#  - report.*: the embedded data against the run's files, decimation, error
#    messages, runs without neurons (GoogleTest, unit).
#  - report_browser: real reports of short sine and neural runs opened from
#    disk in headless Chromium (system); screenshots go to artefacts/.
#  - report_size_60s: a real 60 s run of the default body and its report's
#    size against the 5 MB budget (system, about 1.5 min of physics); its
#    report is then played back in Chromium (report_browser_playback) to
#    measure the frame rate.
add_executable(test_report test_report.cpp)
target_link_libraries(test_report PRIVATE lockworm_report lockworm_run lockworm_neural lockworm_physics
                      GTest::gtest_main lockworm_warnings)
gtest_discover_tests(test_report TEST_PREFIX "report." PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)

find_program(LOCKWORM_CHROMIUM NAMES chromium chromium-browser
             DOC "Chromium for the report's browser tests (Debian package chromium)")
set(report_work ${CMAKE_CURRENT_BINARY_DIR})
set(browser_test ${LOCKWORM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.mjs
    --node-modules ${LOCKWORM_NPM_DIR}/node_modules --chromium ${LOCKWORM_CHROMIUM}
    --artefacts ${report_work}/artefacts)

add_test(NAME report_browser
         COMMAND ${browser_test} --mode pages --lockworm $<TARGET_FILE:lockworm> --work ${report_work}/runs
                 --sine-scene ${CMAKE_CURRENT_SOURCE_DIR}/browser-crawl.json
                 --neural-scene ${CMAKE_CURRENT_SOURCE_DIR}/browser-neural.json)
set_tests_properties(report_browser PROPERTIES LABELS "system" TIMEOUT 300)

add_test(NAME report_size_60s
         COMMAND ${LOCKWORM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/size_budget.mjs --lockworm $<TARGET_FILE:lockworm>
                 --scene ${CMAKE_CURRENT_SOURCE_DIR}/seed-crawl-60s.json --out ${report_work}/runs/crawl-60s
                 --budget-bytes 5000000)
set_tests_properties(report_size_60s PROPERTIES LABELS "system" TIMEOUT 900 FIXTURES_SETUP report_60s)

add_test(NAME report_browser_playback
         COMMAND ${browser_test} --mode playback --report ${report_work}/runs/crawl-60s/report.html)
set_tests_properties(report_browser_playback PROPERTIES LABELS "system" TIMEOUT 300 FIXTURES_REQUIRED report_60s)

if(NOT LOCKWORM_CHROMIUM)
  # scripts/install-deps.sh installs it; without it the browser tests say so.
  set_tests_properties(report_browser report_browser_playback PROPERTIES DISABLED TRUE)
  message(STATUS "chromium not found: the report's browser tests are disabled (scripts/install-deps.sh installs it)")
endif()
