# The softpinch command, run as a user would: every command's help, outputs and exit codes
# (test_cli), the continuation, study and view commands, `stability --hopf`, studies split
# into shards and merged again, and across MPI ranks. They read the command's outputs
# (nlohmann_json); a test that also compares with a library links that one: test_hopf_cli
# the Hopf point of the analysis (softpinch::analysis), test_study_shards the study engine
# (softpinch::studies), test_view_cli whether this build has the viewer (softpinch::app).
foreach(t cli outputs_cli interrupt_cli continuation_cli study_cli sensitivity_cli refusals_cli study_folder_cli
          track_cli orbit_cli)
  softpinch_add_cli_test(test_${t} nlohmann_json::nlohmann_json test_${t}.cpp)
endforeach()
softpinch_add_cli_test(test_hopf_cli softpinch::analysis test_hopf_cli.cpp)
target_link_libraries(test_hopf_cli PRIVATE nlohmann_json::nlohmann_json)
softpinch_add_cli_test(test_view_cli softpinch::app test_view_cli.cpp)

# Studies split into shards (--shard I/N, one job of an array each) and merged again.
softpinch_add_cli_test(test_study_shards softpinch::studies test_study_shards.cpp)

# Studies across MPI ranks: only when the command is built with MPI and mpirun is there
# (with SOFTPINCH_MPIRUN_FLAGS, studies/CMakeLists.txt).
if(SOFTPINCH_MPI_BUILT AND MPIEXEC_EXECUTABLE)
  softpinch_add_cli_test(test_study_mpi nlohmann_json::nlohmann_json test_study_mpi.cpp)
  target_compile_definitions(test_study_mpi PRIVATE SOFTPINCH_MPIRUN="${MPIEXEC_EXECUTABLE}"
                                                    SOFTPINCH_MPIRUN_FLAGS="${SOFTPINCH_MPIRUN_FLAGS}")
endif()

# The 3-D run viewer's page in a browser.
add_subdirectory(viewer)

# README's usage lines against every command's --help.
softpinch_add_cli_test(test_readme_cli nlohmann_json::nlohmann_json test_readme_cli.cpp)
target_compile_definitions(test_readme_cli PRIVATE SOFTPINCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
