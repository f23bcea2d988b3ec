# softpinch_add_library(NAME SOURCES file... [EXCLUDE pattern...])
#
# One layer's library, the same way for every layer: the target softpinch_NAME with the
# alias softpinch::NAME (exported as softpinch::NAME), its headers found from this folder
# (softpinch/NAME/...) and installed with it (*.hpp and the *.hxx they include, but for the
# EXCLUDE patterns: headers private to the layer).
function(softpinch_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;EXCLUDE" ${ARGN})
  add_library(softpinch_${name} ${ARG_SOURCES})
  add_library(softpinch::${name} ALIAS softpinch_${name})
  set_target_properties(softpinch_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME softpinch_${name})
  target_include_directories(softpinch_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  install(TARGETS softpinch_${name} EXPORT softpinchTargets)
  set(_excluded "")
  foreach(_pattern IN LISTS ARG_EXCLUDE)
    list(APPEND _excluded PATTERN ${_pattern} EXCLUDE)
  endforeach()
  install(DIRECTORY softpinch DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          FILES_MATCHING PATTERN "*.hpp" PATTERN "*.hxx" ${_excluded})
endfunction()
