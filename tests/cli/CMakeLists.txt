# End-to-end tests of the `form` binary on bad inputs (tests/cli/*.cpp). The test data are made
# on the fly with the simulator and the reader tests' bag writers; test_driver_layouts.cpp checks
# odometry through each driver's layout against the estimator on the exact scans.
file(GLOB FORM_CLI_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
find_package(PkgConfig REQUIRED)
find_package(BZip2 REQUIRED)
find_package(SQLite3 REQUIRED)
pkg_check_modules(FORM_CLI_TEST_LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(FORM_CLI_TEST_ZSTD REQUIRED IMPORTED_TARGET libzstd)
add_executable(form_cli_tests ${FORM_CLI_TEST_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/../io/bag_writers.cpp
                              ${CMAKE_CURRENT_SOURCE_DIR}/../io/cloud_fixtures.cpp)
target_include_directories(form_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(form_cli_tests PRIVATE form_sim form_io form_eval form_core GTest::gtest_main form_warnings BZip2::BZip2
                      SQLite::SQLite3 PkgConfig::FORM_CLI_TEST_LZ4 PkgConfig::FORM_CLI_TEST_ZSTD)
target_compile_definitions(form_cli_tests PRIVATE FORM_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
                           FORM_CLI_PATH="$<TARGET_FILE:form_cli>" FORM_BINARY_DIR="${PROJECT_BINARY_DIR}")
add_dependencies(form_cli_tests form_cli)
gtest_discover_tests(form_cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS cli)

# Reliability tests (tests/reliability/): hard simulated scenes, determinism, threads, and a
# long bounded-memory run (DISABLED_, run by hand; see test_long_run.cpp).
file(GLOB FORM_RELIABILITY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/../reliability/*.cpp)
add_executable(form_reliability_tests ${FORM_RELIABILITY_SOURCES})
target_include_directories(form_reliability_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(form_reliability_tests PRIVATE form_sim form_io form_core GTest::gtest_main form_warnings)
target_compile_definitions(form_reliability_tests PRIVATE FORM_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
gtest_discover_tests(form_reliability_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS reliability)
