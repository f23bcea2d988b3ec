# The 3-D run viewer (viewer/): its page template, with three.js inlined, built by
# viewer/build.mjs from the npm packages pinned in viewer/package-lock.json, and compiled
# into softpinch_app (softpinch/app/view.hpp). Included from app/CMakeLists.txt,
# in its scope, after softpinch_app is defined.
#
# SOFTPINCH_BUILD_VIEWER: ON, OFF or AUTO (the default): on when npm and node are found, and
# looked for again at every configure, so that a tree first configured without them (README's
# first command installs only what the main job needs) builds the viewer once they are there.
# Without it, the rest builds as before and `softpinch view` says what was missing.
# SOFTPINCH_VIEWER: what this configure decided (for tests/cli/viewer).
find_program(SOFTPINCH_NPM_EXECUTABLE npm)
find_program(SOFTPINCH_NODE_EXECUTABLE NAMES node nodejs)
set(SOFTPINCH_BUILD_VIEWER AUTO CACHE STRING
    "Build the 3-D run viewer page: ON, OFF or AUTO (when node and npm are found; needs the npm registry once)")
set_property(CACHE SOFTPINCH_BUILD_VIEWER PROPERTY STRINGS ON OFF AUTO)
if(NOT SOFTPINCH_BUILD_VIEWER STREQUAL "AUTO")
  set(_viewer_on ${SOFTPINCH_BUILD_VIEWER})
elseif(SOFTPINCH_NPM_EXECUTABLE AND SOFTPINCH_NODE_EXECUTABLE)
  set(_viewer_on ON)
else()
  set(_viewer_on OFF)
endif()
set(SOFTPINCH_VIEWER ${_viewer_on} CACHE INTERNAL "Whether the viewer page is built")

set(_viewer_src ${PROJECT_SOURCE_DIR}/viewer)
set(SOFTPINCH_VIEWER_BUILD_DIR ${PROJECT_BINARY_DIR}/viewer)
if(_viewer_on)
  if(NOT SOFTPINCH_NPM_EXECUTABLE OR NOT SOFTPINCH_NODE_EXECUTABLE)
    message(FATAL_ERROR "softpinch: SOFTPINCH_BUILD_VIEWER needs node and npm (scripts/install-deps.sh installs them); "
                        "configure with -DSOFTPINCH_BUILD_VIEWER=OFF to build without the viewer")
  endif()
  set(_dir ${SOFTPINCH_VIEWER_BUILD_DIR})
  file(MAKE_DIRECTORY ${_dir})
  # The packages, exactly as locked (three.js, esbuild, playwright-core for the browser
  # test; no package downloads a browser).
  add_custom_command(
    OUTPUT ${_dir}/npm-ci.stamp
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${_viewer_src}/package.json ${_viewer_src}/package-lock.json ${_dir}
    COMMAND ${SOFTPINCH_NPM_EXECUTABLE} ci --no-audit --no-fund --ignore-scripts --prefer-offline --loglevel=error
    COMMAND ${CMAKE_COMMAND} -E touch ${_dir}/npm-ci.stamp
    WORKING_DIRECTORY ${_dir}
    DEPENDS ${_viewer_src}/package.json ${_viewer_src}/package-lock.json
    COMMENT "viewer: npm ci (packages of viewer/package-lock.json)"
    VERBATIM)
  file(GLOB _viewer_js CONFIGURE_DEPENDS ${_viewer_src}/src/*.js)
  add_custom_command(
    OUTPUT ${_dir}/view_template.cpp ${_dir}/view_template.html
    COMMAND ${SOFTPINCH_NODE_EXECUTABLE} ${_viewer_src}/build.mjs --modules ${_dir}/node_modules
            --html ${_dir}/view_template.html --cpp ${_dir}/view_template.cpp
    DEPENDS ${_dir}/npm-ci.stamp ${_viewer_src}/build.mjs ${_viewer_src}/index.html ${_viewer_js}
    COMMENT "viewer: page template (three.js inlined)"
    VERBATIM)
  target_sources(softpinch_app PRIVATE ${_dir}/view_template.cpp)
  message(STATUS "softpinch: viewer on (npm: ${SOFTPINCH_NPM_EXECUTABLE})")
else()
  set(_absent "")
  if(NOT SOFTPINCH_NPM_EXECUTABLE)
    list(APPEND _absent npm)
  endif()
  if(NOT SOFTPINCH_NODE_EXECUTABLE)
    list(APPEND _absent node)
  endif()
  if(_absent)
    string(JOIN " and " _absent_text ${_absent})
    string(CONCAT _missing "this softpinch was built without the viewer: ${_absent_text} not found when it was "
                  "configured. Install nodejs and npm (scripts/install-deps.sh), then configure and build again")
  else()
    string(CONCAT _missing "this softpinch was built without the viewer (SOFTPINCH_BUILD_VIEWER=OFF): "
                  "configure with -DSOFTPINCH_BUILD_VIEWER=ON and build again")
  endif()
  target_sources(softpinch_app PRIVATE softpinch/app/view_template_missing.cpp)
  set_source_files_properties(softpinch/app/view_template_missing.cpp PROPERTIES
                              COMPILE_DEFINITIONS "SOFTPINCH_VIEWER_MISSING=\"${_missing}\"")
  message(STATUS "softpinch: viewer off (${_missing})")
endif()
