add_library(softpinch_studies
  softpinch/studies/scenario.cpp
  softpinch/studies/initial_state.cpp
  softpinch/studies/study_design.cpp
  softpinch/studies/study_sample.cpp
  softpinch/studies/study_run.cpp
  softpinch/studies/study_merge.cpp
  softpinch/studies/study_maps.cpp
  softpinch/studies/continuation_run.cpp
  softpinch/studies/continuation_outputs.cpp
  softpinch/studies/hopf_outputs.cpp
  softpinch/studies/trajectory_csv.cpp
  softpinch/studies/json_output.cpp
  softpinch/studies/sampling.cpp
  softpinch/studies/statistics.cpp
  softpinch/studies/plot.cpp
  softpinch/studies/view.cpp
  softpinch/studies/output_file.cpp
  softpinch/studies/interrupt.cpp
  softpinch/studies/progress.cpp
  softpinch/studies/input_text.cpp
  softpinch/studies/run_limits.cpp)
add_library(softpinch::studies ALIAS softpinch_studies)
# The 3-D run viewer's page template (viewer/viewer.cmake: option SOFTPINCH_BUILD_VIEWER).
include(${PROJECT_SOURCE_DIR}/viewer/viewer.cmake)
set_target_properties(softpinch_studies PROPERTIES EXPORT_NAME studies OUTPUT_NAME softpinch_studies)
target_include_directories(softpinch_studies PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(softpinch_studies PUBLIC softpinch::core softpinch::analysis nlohmann_json::nlohmann_json
                                        PRIVATE tomlplusplus::tomlplusplus)
# The studies' parallel loop (parallel_for.hpp); without OpenMP it runs on std::thread.
find_package(OpenMP)
if(OpenMP_CXX_FOUND)
  target_link_libraries(softpinch_studies PUBLIC OpenMP::OpenMP_CXX)
endif()
option(SOFTPINCH_TSAN_LOOP "Run the studies' loop on std::thread (for ThreadSanitizer builds)" OFF)
if(SOFTPINCH_TSAN_LOOP)
  target_compile_definitions(softpinch_studies PUBLIC SOFTPINCH_TSAN)
endif()
include(GNUInstallDirs)
target_compile_definitions(softpinch_studies PRIVATE
  SOFTPINCH_SOURCE_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scenarios"
  SOFTPINCH_INSTALL_SCENARIO_DIR="${CMAKE_INSTALL_FULL_DATADIR}/softpinch/scenarios"
  SOFTPINCH_SOURCE_STUDY_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  SOFTPINCH_INSTALL_STUDY_DIR="${CMAKE_INSTALL_FULL_DATADIR}/softpinch/studies"
  SOFTPINCH_VERSION="${PROJECT_VERSION}")

add_executable(softpinch
  cli/main.cpp
  cli/scenario_args.cpp
  cli/cmd_simulate.cpp
  cli/cmd_desired_compression.cpp
  cli/cmd_parameters.cpp
  cli/cmd_stability.cpp
  cli/cmd_continuation.cpp
  cli/cmd_equilibrium.cpp
  cli/cmd_study.cpp
  cli/cmd_view.cpp)
# Studies across MPI ranks (mpirun -n R softpinch study FILE): study_mpi.cpp, in the command
# only (the installed libraries do not need MPI). Without MPI the command runs as before.
# MPI comes first on the link line, before Ipopt: Debian's sequential MUMPS (under Ipopt)
# exports stubs of MPI_Init, MPI_Comm_rank and MPI_Finalize, and the first library loaded
# that defines a symbol is the one every call gets.
option(SOFTPINCH_WITH_MPI "Build softpinch study's MPI runner when MPI is found" ON)
if(SOFTPINCH_WITH_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # MPI's C interface only, not the old C++ bindings
  find_package(MPI COMPONENTS CXX)
endif()
if(SOFTPINCH_WITH_MPI AND MPI_CXX_FOUND)
  target_sources(softpinch PRIVATE softpinch/studies/study_mpi.cpp)
  target_link_libraries(softpinch PRIVATE MPI::MPI_CXX)
  target_compile_definitions(softpinch PRIVATE SOFTPINCH_WITH_MPI)
  set(SOFTPINCH_MPI_BUILT ON PARENT_SCOPE)
  # For tests/: Open MPI's mpirun wants --allow-run-as-root as root and --oversubscribe for
  # more ranks than cores.
  set(_mpiexec_version "")
  if(MPIEXEC_EXECUTABLE)
    execute_process(COMMAND ${MPIEXEC_EXECUTABLE} --version OUTPUT_VARIABLE _mpiexec_version ERROR_QUIET)
  endif()
  if(_mpiexec_version MATCHES "Open MPI|OpenRTE")
    set(SOFTPINCH_MPIRUN_FLAGS "--allow-run-as-root --oversubscribe" PARENT_SCOPE)
  else()
    set(SOFTPINCH_MPIRUN_FLAGS "" PARENT_SCOPE)
  endif()
  message(STATUS "softpinch: studies across MPI ranks (MPI ${MPI_CXX_VERSION})")
else()
  set(SOFTPINCH_MPI_BUILT OFF PARENT_SCOPE)
  message(STATUS "softpinch: studies without MPI (SOFTPINCH_WITH_MPI=${SOFTPINCH_WITH_MPI}, MPI found: ${MPI_CXX_FOUND})")
endif()
target_link_libraries(softpinch PRIVATE softpinch::studies softpinch::analysis CLI11::CLI11)
# build/softpinch, beside the build's other outputs.
set_target_properties(softpinch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

install(TARGETS softpinch_studies EXPORT softpinchTargets)
install(TARGETS softpinch RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY softpinch DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp"
        PATTERN "study_mpi.hpp" EXCLUDE)  # the MPI runner is the command's, not the libraries'
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/softpinch/scenarios)
install(FILES spin_map.toml stiffness_damping_map.toml pose_basin.toml DESTINATION ${CMAKE_INSTALL_DATADIR}/softpinch/studies)
