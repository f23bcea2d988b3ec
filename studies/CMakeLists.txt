# softpinch::studies: the study engine only. The design and the study file, sampling, one
# sample's evaluation, the journal and resume, the parallel run, shards and their merge,
# statistics. It draws no picture and prints nothing (app/ does). The MPI runner is a
# target of its own, softpinch::studies_mpi.
# The MPI runner's header (study_mpi.hpp) is the command's, not the libraries', and the study
# file's private header (study_file_internal.hpp) the library's own: neither is installed.
softpinch_add_library(studies SOURCES
  softpinch/studies/study_design.cpp
  softpinch/studies/study_file.cpp
  softpinch/studies/study_file_sensitivity.cpp
  softpinch/studies/design_record.cpp
  softpinch/studies/study_sample.cpp
  softpinch/studies/sample_columns.cpp
  softpinch/studies/study_map_data.cpp
  softpinch/studies/study_run.cpp
  softpinch/studies/study_merge.cpp
  softpinch/studies/study_checks.cpp
  softpinch/studies/study_folder.cpp
  softpinch/studies/sampling.cpp
  softpinch/studies/statistics.cpp
  softpinch/studies/sensitivity_design.cpp
  softpinch/studies/sensitivity_indices.cpp
  softpinch/studies/sensitivity_study.cpp
  softpinch/studies/sensitivity_results.cpp
  EXCLUDE "study_mpi.hpp" "*_internal.hpp")
target_link_libraries(softpinch_studies PUBLIC softpinch::io softpinch::analysis PRIVATE tomlplusplus::tomlplusplus)
# The studies' parallel loop (parallel_for.hpp); without OpenMP it runs on std::thread.
find_package(OpenMP)
if(OpenMP_CXX_FOUND)
  target_link_libraries(softpinch_studies PUBLIC OpenMP::OpenMP_CXX)
endif()
option(SOFTPINCH_TSAN_LOOP "Run the studies' loop on std::thread (for ThreadSanitizer builds)" OFF)
if(SOFTPINCH_TSAN_LOOP)
  target_compile_definitions(softpinch_studies PUBLIC SOFTPINCH_TSAN)
endif()
target_compile_definitions(softpinch_studies PRIVATE
  SOFTPINCH_SOURCE_STUDY_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  SOFTPINCH_INSTALL_STUDY_DIR="${CMAKE_INSTALL_FULL_DATADIR}/softpinch/studies"
  SOFTPINCH_VERSION="${PROJECT_VERSION}")

# softpinch::studies_mpi: studies across MPI ranks (mpirun -n R softpinch study FILE). Not
# installed: the installed libraries do not need MPI. MPI comes first on the link line,
# before Ipopt: Debian's sequential MUMPS (under Ipopt) exports stubs of MPI_Init,
# MPI_Comm_rank and MPI_Finalize, and the first library loaded that defines a symbol is
# the one every call gets.
option(SOFTPINCH_WITH_MPI "Build softpinch study's MPI runner when MPI is found" ON)
if(SOFTPINCH_WITH_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # MPI's C interface only, not the old C++ bindings
  find_package(MPI COMPONENTS CXX)
endif()
if(SOFTPINCH_WITH_MPI AND MPI_CXX_FOUND)
  add_library(softpinch_studies_mpi STATIC softpinch/studies/study_mpi.cpp softpinch/studies/study_mpi_master.cpp
              softpinch/studies/study_mpi_worker.cpp)
  add_library(softpinch::studies_mpi ALIAS softpinch_studies_mpi)
  target_link_libraries(softpinch_studies_mpi PUBLIC MPI::MPI_CXX softpinch::studies)
  target_compile_definitions(softpinch_studies_mpi PUBLIC SOFTPINCH_WITH_MPI)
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

install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/softpinch/scenarios)
install(FILES spin_map.toml stiffness_damping_map.toml damping_decades.toml pose_basin.toml grasp_sensitivity.toml grasp_screening.toml DESTINATION ${CMAKE_INSTALL_DATADIR}/softpinch/studies)
