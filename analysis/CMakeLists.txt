find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(NLopt REQUIRED)

add_library(softpinch_analysis
  softpinch/analysis/balance.cpp
  softpinch/analysis/equilibrium.cpp
  softpinch/analysis/equilibrium_branch.cpp
  softpinch/analysis/equilibrium_ipopt.cpp
  softpinch/analysis/equilibrium_nlopt.cpp
  softpinch/analysis/movement_step.cpp
  softpinch/analysis/stability.cpp
  softpinch/analysis/hopf.cpp
  softpinch/analysis/paper_claims.cpp)
add_library(softpinch::analysis ALIAS softpinch_analysis)
set_target_properties(softpinch_analysis PROPERTIES EXPORT_NAME analysis OUTPUT_NAME softpinch_analysis)
target_include_directories(softpinch_analysis PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(softpinch_analysis PUBLIC softpinch::core PRIVATE PkgConfig::IPOPT NLopt::nlopt)

install(TARGETS softpinch_analysis EXPORT softpinchTargets)
# The public headers and the template code they include (*.hxx); the equilibrium's private
# header stays out.
install(DIRECTORY softpinch DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp" PATTERN "*.hxx"
        PATTERN "*_internal.hpp" EXCLUDE)
