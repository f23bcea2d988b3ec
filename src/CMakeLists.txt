add_library(softpinch_core
  softpinch/parameters.cpp
  softpinch/model.cpp
  softpinch/pose.cpp
  softpinch/observables.cpp
  softpinch/simulator.cpp
  softpinch/instantiate.cpp)
add_library(softpinch::core ALIAS softpinch_core)
set_target_properties(softpinch_core PROPERTIES EXPORT_NAME core OUTPUT_NAME softpinch_core)
target_include_directories(softpinch_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(softpinch_core PUBLIC Eigen3::Eigen)
target_compile_features(softpinch_core PUBLIC cxx_std_20)

install(TARGETS softpinch_core EXPORT softpinchTargets)
install(DIRECTORY softpinch DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
