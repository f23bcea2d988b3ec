# The find_dependency() calls of the installed softpinchConfig.cmake, derived from what the
# exported libraries really link: every imported target in the LINK_LIBRARIES of
# softpinch_core, _analysis, _io, _studies and _app, PRIVATE ones included (the
# libraries are static by default, so a consumer links their private dependencies too).
# Include after the libraries are defined; sets SOFTPINCH_FIND_DEPENDENCIES for
# cmake/softpinchConfig.cmake.in.

# Imported target -> the lines that define it in a consumer.
set(_softpinch_find_Eigen3 "find_dependency(Eigen3 3.4 NO_MODULE)")
set(_softpinch_find_nlohmann_json "find_dependency(nlohmann_json 3)")
set(_softpinch_find_tomlplusplus "find_dependency(tomlplusplus)")
set(_softpinch_find_NLopt "find_dependency(NLopt)")
set(_softpinch_find_OpenMP "find_dependency(OpenMP)")
set(_softpinch_find_Threads "find_dependency(Threads)")
set(_softpinch_find_MPI "find_dependency(MPI COMPONENTS CXX)")
# Ipopt has no CMake package on Debian: pkg-config, as analysis/CMakeLists.txt finds it.
set(_softpinch_find_PkgConfig_IPOPT
    "find_dependency(PkgConfig)\nif(NOT TARGET PkgConfig::IPOPT)\n  pkg_check_modules(IPOPT REQUIRED QUIET IMPORTED_TARGET ipopt)\nendif()")

set(_softpinch_deps "")
foreach(_lib softpinch_core softpinch_analysis softpinch_io softpinch_studies softpinch_app)
  get_target_property(_links ${_lib} LINK_LIBRARIES)
  if(_links)
    string(REGEX MATCHALL "[A-Za-z0-9_]+::[A-Za-z0-9_]+" _names "${_links}")
    list(APPEND _softpinch_deps ${_names})
  endif()
endforeach()
list(REMOVE_DUPLICATES _softpinch_deps)

set(SOFTPINCH_FIND_DEPENDENCIES "")
set(_softpinch_done "")
foreach(_target IN LISTS _softpinch_deps)
  string(REGEX REPLACE "::.*" "" _ns "${_target}")
  if(_ns STREQUAL "softpinch")
    continue()
  endif()
  if(_target STREQUAL "PkgConfig::IPOPT")
    set(_key PkgConfig_IPOPT)
  else()
    set(_key ${_ns})
  endif()
  if(_key IN_LIST _softpinch_done)
    continue()
  endif()
  if(NOT DEFINED _softpinch_find_${_key})
    message(WARNING "softpinch: the installed package does not know how to find ${_target}, which the "
                    "exported libraries link; add it to cmake/softpinchDependencies.cmake")
    continue()
  endif()
  string(APPEND SOFTPINCH_FIND_DEPENDENCIES "${_softpinch_find_${_key}}\n")
  list(APPEND _softpinch_done ${_key})
endforeach()
