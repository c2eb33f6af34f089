find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(yaml-cpp REQUIRED)
file(GLOB FORM_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(form_cli ${FORM_APP_SOURCES})
set_target_properties(form_cli PROPERTIES OUTPUT_NAME form RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_compile_definitions(form_cli PRIVATE FORM_VERSION="${PROJECT_VERSION}")
target_link_libraries(form_cli PRIVATE form_core form_io form_eval form_sim CLI11::CLI11 fmt::fmt yaml-cpp form_warnings)

# `form report` opened in headless Chromium (skipped when chromium is not installed).
if(FORM_BUILD_TESTS)
  enable_testing()
  add_test(NAME report_renders_in_chromium
           COMMAND ${CMAKE_SOURCE_DIR}/tests/browser/report_in_chromium.sh $<TARGET_FILE:form_cli>)
  set_tests_properties(report_renders_in_chromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
