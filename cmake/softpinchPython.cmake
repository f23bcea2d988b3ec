# SOFTPINCH_WITH_PYTHON (ON, OFF or AUTO, the default): the Python module (python/) for
# Debian's interpreter, built when pybind11 and numpy are found (AUTO) or required (ON).
# Sets SOFTPINCH_PYTHON to whether it is built. Included before the libraries: a Python
# extension links them, so they are compiled position-independent.
set(SOFTPINCH_WITH_PYTHON AUTO CACHE STRING "Build the Python module: ON, OFF or AUTO (when pybind11 and numpy are found)")
set_property(CACHE SOFTPINCH_WITH_PYTHON PROPERTY STRINGS ON OFF AUTO)
set(SOFTPINCH_PYTHON OFF)
if(NOT SOFTPINCH_WITH_PYTHON STREQUAL "OFF")
  # Debian's interpreter, the one python3-numpy and python3-pybind11 install into, rather
  # than whichever python3 comes first on PATH; -DPython3_EXECUTABLE=... chooses another.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter the module is built for")
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG QUIET)
  if(Python3_FOUND AND Python3_NumPy_FOUND AND pybind11_FOUND)
    set(SOFTPINCH_PYTHON ON)
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
    message(STATUS "softpinch: the Python module for ${Python3_EXECUTABLE} (Python ${Python3_VERSION}, "
                   "numpy ${Python3_NumPy_VERSION}, pybind11 ${pybind11_VERSION})")
  elseif(SOFTPINCH_WITH_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "softpinch: SOFTPINCH_WITH_PYTHON=ON, but the Python module needs Python 3 with its "
                        "headers, numpy and pybind11 (Debian: python3-dev python3-numpy pybind11-dev)")
  else()
    message(STATUS "softpinch: no Python module (needs python3-dev, python3-numpy, pybind11-dev)")
  endif()
endif()
