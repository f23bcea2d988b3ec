# GoogleTest suite, one folder a layer; each test file becomes one executable whose tests
# ctest discovers one by one, linked to its own layer's library only, so that its link line
# says which layer it tests:
#
#   softpinch_add_test(test_foo softpinch::core test_foo.cpp [more sources...])
#   softpinch_add_cli_test(test_bar test_bar.cpp [more sources...])  # runs the softpinch command
#
#   core/      softpinch::core      model, kinematics, contact, constraints, dynamics, controller,
#                                   energy, integrator, simulator
#   analysis/  softpinch::analysis  equilibria, linearisation, continuation, Hopf
#   io/        softpinch::io        checked outputs, number grammar, scenarios, run control
#   studies/   softpinch::studies   designs, sampling, samples, runs, statistics
#   app/       softpinch::app       the commands' computations and outputs, the viewer's data
#   cli/       the softpinch command, run as a user would (and the viewer's page in a browser)
#   support/   shared fixtures and helpers (header-only)
#
# The tests are meant to run optimised (Release).
include(GoogleTest)

function(softpinch_add_test name layer)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ${layer} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/support)
  # The test program's name: each test's own scratch folder (support/test_files.hpp).
  target_compile_definitions(${name} PRIVATE SOFTPINCH_TEST_PROGRAM="${name}")
  # No TIMEOUT property: it would override `ctest --timeout`; the default limit is
  # DART_TESTING_TIMEOUT (top-level CMakeLists.txt).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# A test of the softpinch command: the executable's path (and the test scenarios' folder) as
# macros, the command built first. LAYER is a library the test also compares with, or
# nlohmann_json::nlohmann_json where it only reads the command's outputs.
function(softpinch_add_cli_test name layer)
  softpinch_add_test(${name} ${layer} ${ARGN})
  target_compile_definitions(${name} PRIVATE SOFTPINCH_EXE="$<TARGET_FILE:softpinch>"
                                             SOFTPINCH_TEST_SCENARIOS="${CMAKE_CURRENT_FUNCTION_LIST_DIR}/scenarios")
  add_dependencies(${name} softpinch)
endfunction()

add_subdirectory(core)
add_subdirectory(analysis)
add_subdirectory(io)
add_subdirectory(studies)
add_subdirectory(app)
add_subdirectory(cli)
if(SOFTPINCH_PYTHON)
  add_subdirectory(python)
endif()

# The installed package works for a consumer project: install this build tree into a fresh
# prefix, configure and build tests/consumer against it (find_package(softpinch), linking
# softpinch::core, ::analysis, ::io, ::studies and ::app), and run it.
list(JOIN SOFTPINCH_SANITIZE_FLAGS " " _consumer_flags)  # a sanitizer build's libraries need its runtime
add_test(NAME consumer_project
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
                 -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
                 -DDATADIR=${CMAKE_INSTALL_DATADIR} -DCXX=${CMAKE_CXX_COMPILER} -DGENERATOR=${CMAKE_GENERATOR}
                 "-DCXX_FLAGS=${_consumer_flags}" "-DPYTHON=$<$<BOOL:${SOFTPINCH_PYTHON}>:${Python3_EXECUTABLE}>"
                 "-DPYTHON_DIR=${SOFTPINCH_PYTHON_INSTALL_DIR}" -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(consumer_project PROPERTIES LABELS package)
