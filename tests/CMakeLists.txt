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
  # No TIMEOUT property: it would override `ctest --timeout`; the default limit is
  # DART_TESTING_TIMEOUT (top-level CMakeLists.txt).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# Physics of the core model, one file per stage.
softpinch_add_test(test_kinematics test_kinematics.cpp)
softpinch_add_test(test_contact test_contact.cpp)
softpinch_add_test(test_constraints test_constraints.cpp)
softpinch_add_test(test_dynamics test_dynamics.cpp)
softpinch_add_test(test_energy test_energy.cpp)
softpinch_add_test(test_desired_compression test_desired_compression.cpp)
softpinch_add_test(test_parameter_derivatives test_parameter_derivatives.cpp)
softpinch_add_test(test_pose test_pose.cpp)
softpinch_add_test(test_integrator test_integrator.cpp)
softpinch_add_test(test_dop853 test_dop853.cpp)
softpinch_add_test(test_simulator test_simulator.cpp)
softpinch_add_test(test_simulator_checks test_simulator_checks.cpp)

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
# Checked all-or-nothing output files, number grammar, progress, run limits, interrupts.
softpinch_add_test(test_outputs test_outputs.cpp)
target_link_libraries(test_outputs PRIVATE softpinch::studies)

# Linearised stability.
softpinch_add_test(test_stability test_stability.cpp)
target_link_libraries(test_stability PRIVATE softpinch::analysis)
softpinch_add_test(test_equilibrium_branch test_equilibrium_branch.cpp)
target_link_libraries(test_equilibrium_branch PRIVATE softpinch::analysis)

# Continuation of equilibrium families (header-only; analytic problems, no model needed).
softpinch_add_test(test_continuation test_continuation.cpp)
target_include_directories(test_continuation PRIVATE ${PROJECT_SOURCE_DIR}/analysis)

# Equilibria: minimising movement (Ipopt, NLopt), Newton polish, exact derivatives.
softpinch_add_test(test_equilibrium test_equilibrium.cpp)
target_link_libraries(test_equilibrium PRIVATE softpinch::analysis softpinch::studies)

# Parameter studies: designs (Philox, Latin hypercube, scrambled Sobol) and proportions.
softpinch_add_test(test_sampling test_sampling.cpp)
target_link_libraries(test_sampling PRIVATE softpinch::studies)
softpinch_add_test(test_statistics test_statistics.cpp)
target_link_libraries(test_statistics PRIVATE softpinch::studies)

# Parameter studies: the design, one sample, the parallel resumable runner, maps, and
# Ipopt called from several threads at once.
softpinch_add_test(test_study test_study.cpp)
target_link_libraries(test_study PRIVATE softpinch::studies)
softpinch_add_test(test_ipopt_threads test_ipopt_threads.cpp)
target_link_libraries(test_ipopt_threads PRIVATE softpinch::analysis softpinch::studies)

# The installed package works for a consumer project: install this build tree into a fresh
# prefix, configure and build tests/consumer against it (find_package(softpinch), linking
# softpinch::core, ::analysis and ::studies), and run it.
list(JOIN SOFTPINCH_SANITIZE_FLAGS " " _consumer_flags)  # a sanitizer build's libraries need its runtime
add_test(NAME consumer_project
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
                 -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
                 -DDATADIR=${CMAKE_INSTALL_DATADIR} -DCXX=${CMAKE_CXX_COMPILER} -DGENERATOR=${CMAKE_GENERATOR}
                 "-DCXX_FLAGS=${_consumer_flags}" -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(consumer_project PROPERTIES LABELS package)

# The 3-D run viewer: its data (test_view) and its page in headless Chromium (viewer_browser).
add_subdirectory(viewer)
softpinch_add_test(test_study_cli test_study_cli.cpp)
target_compile_definitions(test_study_cli PRIVATE SOFTPINCH_EXE="$<TARGET_FILE:softpinch>")
add_dependencies(test_study_cli softpinch)

# Studies split into shards (--shard I/N, one job of an array each) and merged again.
softpinch_add_test(test_study_shards test_study_shards.cpp)
target_link_libraries(test_study_shards PRIVATE softpinch::studies nlohmann_json::nlohmann_json)
target_compile_definitions(test_study_shards PRIVATE SOFTPINCH_EXE="$<TARGET_FILE:softpinch>")
add_dependencies(test_study_shards softpinch)
# Studies across MPI ranks: only when the command is built with MPI and mpirun is there
# (with SOFTPINCH_MPIRUN_FLAGS, studies/CMakeLists.txt).
if(SOFTPINCH_MPI_BUILT AND MPIEXEC_EXECUTABLE)
  softpinch_add_test(test_study_mpi test_study_mpi.cpp)
  target_link_libraries(test_study_mpi PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(test_study_mpi PRIVATE SOFTPINCH_EXE="$<TARGET_FILE:softpinch>"
                                                    SOFTPINCH_MPIRUN="${MPIEXEC_EXECUTABLE}"
                                                    SOFTPINCH_MPIRUN_FLAGS="${SOFTPINCH_MPIRUN_FLAGS}")
  add_dependencies(test_study_mpi softpinch)
endif()

# The Hopf point of the spin mode in c_phi, at an equilibrium and along a stiffness branch.
softpinch_add_test(test_hopf test_hopf.cpp)
target_link_libraries(test_hopf PRIVATE softpinch::analysis softpinch::studies nlohmann_json::nlohmann_json)
target_compile_definitions(test_hopf PRIVATE SOFTPINCH_EXE="$<TARGET_FILE:softpinch>"
                                             SOFTPINCH_TEST_SCENARIOS="${CMAKE_CURRENT_SOURCE_DIR}/scenarios")
add_dependencies(test_hopf softpinch)

# Continuation of X_d on the pinch, and the continuation command.
softpinch_add_test(test_continuation_pinch test_continuation_pinch.cpp)
target_link_libraries(test_continuation_pinch PRIVATE softpinch::analysis softpinch::studies)
softpinch_add_test(test_continuation_cli test_continuation_cli.cpp)
target_link_libraries(test_continuation_cli PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(test_continuation_cli PRIVATE SOFTPINCH_EXE="$<TARGET_FILE:softpinch>")
add_dependencies(test_continuation_cli softpinch)
