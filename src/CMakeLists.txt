softpinch_add_library(core SOURCES
  softpinch/parameters.cpp
  softpinch/model.cpp
  softpinch/number_text.cpp
  softpinch/pose.cpp
  softpinch/observables.cpp
  softpinch/simulator.cpp
  softpinch/closed_loop_jacobian.cpp
  softpinch/stable_step.cpp
  softpinch/stop_request.cpp
  softpinch/instantiate.cpp)
target_link_libraries(softpinch_core PUBLIC Eigen3::Eigen)
target_compile_features(softpinch_core PUBLIC cxx_std_20)

