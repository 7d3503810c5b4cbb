include(GoogleTest)

# drawerbench_test(<name> SOURCES ... LIBS ...): one GoogleTest binary, tests discovered by ctest.
function(drawerbench_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main drawerbench_warnings)
  target_compile_definitions(${name} PRIVATE
    DRAWERBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DRAWERBENCH_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
  # A hung network test must fail fast instead of stalling the run.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 120)
endfunction()

add_subdirectory(unit)
add_subdirectory(integration)
if(DRAWERBENCH_BUILD_GUI)
  add_subdirectory(gui)
endif()

add_test(NAME repository.readme_test_command_matches_ci
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repository/check_readme_commands.sh
                 ${PROJECT_SOURCE_DIR})
add_test(NAME repository.desktop_entry_and_metainfo_valid
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/repository/check_desktop_files.sh
                 ${PROJECT_SOURCE_DIR} ${PROJECT_VERSION})
