# The core library: scan, features, map, solver, pipeline. No I/O, CLI or simulator here.
file(GLOB FORM_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(form_core STATIC ${FORM_CORE_SOURCES})
add_library(form::core ALIAS form_core)
target_include_directories(form_core PUBLIC ${PROJECT_SOURCE_DIR}/cpp)
target_link_libraries(form_core PUBLIC Eigen3::Eigen TBB::tbb tsl::robin_map PRIVATE form_warnings)
set_target_properties(form_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
