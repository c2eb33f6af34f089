# libFuzzer targets, one per reader (scripts/fuzz.sh builds and runs them). Only with clang:
# configure with -DCMAKE_CXX_COMPILER=clang++ -DFORM_FUZZ=ON and, so that the libraries are
# instrumented too, CMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined".
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "FORM_FUZZ needs clang (libFuzzer); fuzz targets skipped")
  return()
endif()
# clang warns about things gcc does not; in this build only, warnings stay warnings.
set_property(TARGET form_warnings APPEND PROPERTY INTERFACE_COMPILE_OPTIONS -Wno-error)

file(GLOB FORM_FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${FORM_FUZZ_TARGETS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE form_io form_core)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endforeach()

# Seed writer, reusing the reader tests' bag writers.
find_package(GTest REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(BZip2 REQUIRED)
find_package(SQLite3 REQUIRED)
pkg_check_modules(FORM_FUZZ_LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(FORM_FUZZ_ZSTD REQUIRED IMPORTED_TARGET libzstd)
add_executable(form_fuzz_seeds make_seeds.cpp ${PROJECT_SOURCE_DIR}/tests/io/bag_writers.cpp
                               ${PROJECT_SOURCE_DIR}/tests/io/cloud_fixtures.cpp)
target_include_directories(form_fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_definitions(form_fuzz_seeds PRIVATE FORM_BINARY_DIR="${PROJECT_BINARY_DIR}")
target_link_libraries(form_fuzz_seeds PRIVATE form_io form_core GTest::gtest BZip2::BZip2 SQLite::SQLite3
                      PkgConfig::FORM_FUZZ_LZ4 PkgConfig::FORM_FUZZ_ZSTD)
target_link_options(form_fuzz_seeds PRIVATE -fsanitize=address,undefined)
set_target_properties(form_fuzz_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
