# Python bindings: the extension `form._form` (pybind11) built into <build>/python/form/
# beside a copy of the pure-Python package files, so that folder's parent is importable.
file(GLOB FORM_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(form_python MODULE NO_EXTRAS ${FORM_PY_SOURCES})
set(FORM_PY_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/form)
set_target_properties(form_python PROPERTIES
  OUTPUT_NAME _form
  LIBRARY_OUTPUT_DIRECTORY ${FORM_PY_PACKAGE_DIR})
target_compile_definitions(form_python PRIVATE FORM_VERSION="${PROJECT_VERSION}")
target_link_libraries(form_python PRIVATE form_core form_io form_eval form_sim form_warnings)

# The package's .py files, copied at build time (edits are picked up by the next build).
file(GLOB FORM_PY_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/form/*.py)
set(FORM_PY_COPIES)
foreach(src ${FORM_PY_FILES})
  get_filename_component(name ${src} NAME)
  add_custom_command(OUTPUT ${FORM_PY_PACKAGE_DIR}/${name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${src} ${FORM_PY_PACKAGE_DIR}/${name}
    DEPENDS ${src} COMMENT "form python: ${name}")
  list(APPEND FORM_PY_COPIES ${FORM_PY_PACKAGE_DIR}/${name})
endforeach()
add_custom_target(form_python_files ALL DEPENDS ${FORM_PY_COPIES})
add_dependencies(form_python form_python_files)

if(FORM_BUILD_TESTS)
  add_test(NAME python_tests
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_tests PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};FORM_BIN=$<TARGET_FILE:form_cli>"
    TIMEOUT 600)
endif()
