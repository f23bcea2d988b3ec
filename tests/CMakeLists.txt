# GoogleTest suite. Each test file becomes one executable, linked to the core library and
# gtest_main, whose tests ctest discovers one by one:
#
#   softpinch_add_test(test_foo test_foo.cpp [more sources...])
#
# The tests are meant to run optimised (Release); the whole suite takes well under a minute.
include(GoogleTest)

function(softpinch_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE softpinch::core GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_FUNCTION_LIST_DIR})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

# Physics of the core model, one file per stage.
softpinch_add_test(test_kinematics test_kinematics.cpp)
softpinch_add_test(test_contact test_contact.cpp)
softpinch_add_test(test_constraints test_constraints.cpp)
softpinch_add_test(test_dynamics test_dynamics.cpp)
softpinch_add_test(test_energy test_energy.cpp)
softpinch_add_test(test_desired_compression test_desired_compression.cpp)
softpinch_add_test(test_pose test_pose.cpp)
softpinch_add_test(test_integrator test_integrator.cpp)
softpinch_add_test(test_simulator test_simulator.cpp)

# The hot path allocates nothing: Eigen's own malloc check is armed in this test only
# (it needs assertions on, hence -UNDEBUG), and the test also counts every malloc.
softpinch_add_test(test_allocation test_allocation.cpp)
target_compile_definitions(test_allocation PRIVATE EIGEN_RUNTIME_NO_MALLOC)
target_compile_options(test_allocation PRIVATE -UNDEBUG)

# Scenarios and the command line.
softpinch_add_test(test_scenario test_scenario.cpp)
target_link_libraries(test_scenario PRIVATE softpinch::studies)
softpinch_add_test(test_cli test_cli.cpp)
target_link_libraries(test_cli PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli PRIVATE SOFTPINCH_EXE="$<TARGET_FILE:softpinch>"
                                            SOFTPINCH_TEST_SCENARIOS="${CMAKE_CURRENT_SOURCE_DIR}/scenarios")
add_dependencies(test_cli softpinch)

# Linearised stability.
softpinch_add_test(test_stability test_stability.cpp)
target_link_libraries(test_stability PRIVATE softpinch::analysis)

# Equilibria: minimising movement (Ipopt, NLopt), Newton polish, exact derivatives.
softpinch_add_test(test_equilibrium test_equilibrium.cpp)
target_link_libraries(test_equilibrium PRIVATE softpinch::analysis softpinch::studies)
