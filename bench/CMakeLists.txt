# form_bench: Google Benchmark microbenchmarks of the hot kernels (bench/*.cpp).
# form_pipeline_bench: the whole pipeline on real and simulated datasets (bench/pipeline/*.cpp).
find_package(benchmark QUIET)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)

file(GLOB FORM_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(benchmark_FOUND AND FORM_BENCH_SOURCES)
  add_executable(form_bench ${FORM_BENCH_SOURCES})
  target_link_libraries(form_bench PRIVATE form_core form_sim benchmark::benchmark form_warnings)
  set_target_properties(form_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
else()
  message(STATUS "Google Benchmark not found: form_bench is not built")
endif()

file(GLOB FORM_PIPELINE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/*.cpp)
add_executable(form_pipeline_bench ${FORM_PIPELINE_BENCH_SOURCES})
# Where the real data lives (scripts/bench.sh points builds of other commits here too).
set(FORM_BENCH_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Folder holding data/ for the pipeline benchmark")
target_compile_definitions(form_pipeline_bench PRIVATE FORM_SHARED_DIR="${FORM_BENCH_SHARED_DIR}")
target_link_libraries(form_pipeline_bench PRIVATE form_core form_io form_eval form_sim CLI11::CLI11 fmt::fmt
                                                  nlohmann_json::nlohmann_json form_warnings)
set_target_properties(form_pipeline_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# Tests of the pipeline benchmark's dataset specs and variants, and one short run of it.
if(FORM_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(form_pipeline_bench_tests ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_pipeline_bench.cpp
                                           ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/datasets.cpp
                                           ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/variants.cpp)
  target_include_directories(form_pipeline_bench_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(form_pipeline_bench_tests PRIVATE FORM_SHARED_DIR="${FORM_BENCH_SHARED_DIR}"
                             FORM_PIPELINE_BENCH_PATH="$<TARGET_FILE:form_pipeline_bench>")
  target_link_libraries(form_pipeline_bench_tests PRIVATE form_core form_io form_sim fmt::fmt
                        nlohmann_json::nlohmann_json GTest::gtest_main form_warnings)
  add_dependencies(form_pipeline_bench_tests form_pipeline_bench)
  gtest_discover_tests(form_pipeline_bench_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120 LABELS bench)
endif()
