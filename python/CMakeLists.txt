# The Python module `softpinch`: the package folder build/python/softpinch/ (__init__.py and
# the compiled _core), so PYTHONPATH=build/python imports it from the build tree; installed
# into the prefix's site-packages. It calls softpinch::app, as the command line does.
pybind11_add_module(softpinch_python MODULE
  src/module.cpp
  src/convert.cpp
  src/interruptible.cpp
  src/bind_run.cpp
  src/bind_analysis.cpp
  src/bind_study.cpp
  src/bind_track.cpp
  src/bind_orbit.cpp
  src/state.cpp)
target_link_libraries(softpinch_python PRIVATE softpinch::app)
target_compile_definitions(softpinch_python PRIVATE SOFTPINCH_VERSION="${PROJECT_VERSION}")
set(SOFTPINCH_PYTHON_PACKAGE_DIR ${PROJECT_BINARY_DIR}/python/softpinch)
set_target_properties(softpinch_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${SOFTPINCH_PYTHON_PACKAGE_DIR})
# The type stubs (written by make_stubs.py from the module, checked by tests/python/test_stubs.py)
# and PEP 561's marker travel with the package.
foreach(_file __init__.py _arguments.py __init__.pyi py.typed)
  configure_file(softpinch/${_file} ${SOFTPINCH_PYTHON_PACKAGE_DIR}/${_file} COPYONLY)
endforeach()

# The prefix's site directory in the interpreter's own layout (lib/python3.X/site-packages).
execute_process(
  COMMAND ${Python3_EXECUTABLE} -c
          "import os, sysconfig; print(os.path.relpath(sysconfig.get_path('platlib', 'posix_prefix', vars={'platbase': '/p', 'base': '/p'}), '/p'))"
  OUTPUT_VARIABLE _site OUTPUT_STRIP_TRAILING_WHITESPACE)
set(SOFTPINCH_PYTHON_INSTALL_DIR ${_site} CACHE STRING "Where the Python package is installed, under the prefix")
install(TARGETS softpinch_python LIBRARY DESTINATION ${SOFTPINCH_PYTHON_INSTALL_DIR}/softpinch)
install(FILES softpinch/__init__.py softpinch/_arguments.py softpinch/__init__.pyi softpinch/py.typed
        DESTINATION ${SOFTPINCH_PYTHON_INSTALL_DIR}/softpinch)
