find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(NLopt REQUIRED)

# The equilibrium's private header (*_internal.hpp) is not installed.
softpinch_add_library(analysis SOURCES
  softpinch/analysis/balance.cpp
  softpinch/analysis/equilibrium.cpp
  softpinch/analysis/equilibrium_branch.cpp
  softpinch/analysis/equilibrium_ipopt.cpp
  softpinch/analysis/equilibrium_nlopt.cpp
  softpinch/analysis/movement_step.cpp
  softpinch/analysis/stability.cpp
  softpinch/analysis/hopf.cpp
  softpinch/analysis/hopf_normal_form.cpp
  softpinch/analysis/paper_claims.cpp
  softpinch/analysis/family_member.cpp
  softpinch/analysis/spin_windows.cpp
  softpinch/analysis/family_track.cpp
  softpinch/analysis/section_return.cpp
  softpinch/analysis/spin_envelope.cpp
  softpinch/analysis/orbit_shooting.cpp
  softpinch/analysis/orbit_continuation.cpp
  softpinch/analysis/closed_loop_orbit.cpp
  EXCLUDE "*_internal.hpp")
target_link_libraries(softpinch_analysis PUBLIC softpinch::core PRIVATE PkgConfig::IPOPT NLopt::nlopt)

