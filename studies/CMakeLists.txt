add_library(softpinch_studies
  softpinch/studies/scenario.cpp
  softpinch/studies/trajectory_csv.cpp
  softpinch/studies/json_output.cpp
  softpinch/studies/plot.cpp)
add_library(softpinch::studies ALIAS softpinch_studies)
set_target_properties(softpinch_studies PROPERTIES EXPORT_NAME studies OUTPUT_NAME softpinch_studies)
target_include_directories(softpinch_studies PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(softpinch_studies PUBLIC softpinch::core nlohmann_json::nlohmann_json
                                        PRIVATE tomlplusplus::tomlplusplus)
include(GNUInstallDirs)
target_compile_definitions(softpinch_studies PRIVATE
  SOFTPINCH_SOURCE_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scenarios"
  SOFTPINCH_INSTALL_SCENARIO_DIR="${CMAKE_INSTALL_FULL_DATADIR}/softpinch/scenarios")

add_executable(softpinch
  cli/main.cpp
  cli/scenario_args.cpp
  cli/cmd_simulate.cpp
  cli/cmd_desired_compression.cpp
  cli/cmd_parameters.cpp
  cli/cmd_stability.cpp
  cli/cmd_equilibrium.cpp)
target_link_libraries(softpinch PRIVATE softpinch::studies softpinch::analysis CLI11::CLI11)
# build/softpinch, beside the build's other outputs.
set_target_properties(softpinch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

install(TARGETS softpinch_studies EXPORT softpinchTargets)
install(TARGETS softpinch RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY softpinch DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/softpinch/scenarios)
