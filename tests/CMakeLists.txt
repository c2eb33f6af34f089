find_package(GTest REQUIRED)
include(GoogleTest)

# One test executable per library; each folder's *.cpp files are globbed so that
# adding a test file needs no CMake edit.
function(form_add_tests name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(${name} ${srcs})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main form_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    FORM_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
    FORM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

form_add_tests(form_core_tests core form_core)
form_add_tests(form_io_tests io form_io form_core)
form_add_tests(form_eval_tests eval form_eval form_core)
form_add_tests(form_sim_tests sim form_sim form_io form_eval form_core)
add_subdirectory(cli)
