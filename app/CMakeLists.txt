# softpinch::app: what each command computes and writes, as library functions that return
# result structs (the simulate, equilibrium and stability reports, continuation, the Hopf
# point and curve, the study pictures, the 3-D view). The command line (app/cli/) and the
# Python module share it. Nothing here prints: diagnostics travel in the results.
softpinch_add_library(app SOURCES
  softpinch/app/continuation_branch.cpp softpinch/app/continuation_files.cpp softpinch/app/hopf_curve_files.cpp
  softpinch/app/study_map_grid.cpp softpinch/app/study_maps.cpp softpinch/app/view.cpp softpinch/app/simulate.cpp
  softpinch/app/equilibrium.cpp softpinch/app/stability.cpp softpinch/app/hopf_criticality.cpp
  softpinch/app/continuation.cpp softpinch/app/study_replay.cpp
  softpinch/app/sensitivity_pictures.cpp softpinch/app/track.cpp softpinch/app/track_files.cpp
  softpinch/app/orbit.cpp softpinch/app/orbit_files.cpp
  softpinch/app/study.cpp)
target_link_libraries(softpinch_app PUBLIC softpinch::studies softpinch::analysis softpinch::io)
# The 3-D run viewer's page template (viewer/viewer.cmake: option SOFTPINCH_BUILD_VIEWER).
include(${PROJECT_SOURCE_DIR}/viewer/viewer.cmake)

# The softpinch command: parse, call app, print (one file per command).
add_executable(softpinch
  cli/main.cpp
  cli/scenario_args.cpp
  cli/cmd_simulate.cpp
  cli/cmd_scenario_info.cpp
  cli/cmd_stability.cpp
  cli/cmd_continuation.cpp
  cli/cmd_equilibrium.cpp
  cli/cmd_study.cpp
  cli/cmd_study_merge.cpp
  cli/study_printing.cpp
  cli/cmd_view.cpp
  cli/cmd_track.cpp
  cli/cmd_orbit.cpp)
# MPI first on the link line (studies/CMakeLists.txt says why).
if(TARGET softpinch::studies_mpi)
  target_link_libraries(softpinch PRIVATE softpinch::studies_mpi)
endif()
target_link_libraries(softpinch PRIVATE softpinch::app CLI11::CLI11)
# build/softpinch, beside the build's other outputs.
set_target_properties(softpinch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
install(TARGETS softpinch RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
