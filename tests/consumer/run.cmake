# CTest test consumer_project: install the build tree into a fresh prefix, configure and
# build tests/consumer against it, and run it on the installed paper scenario.
#   cmake -DBUILD_DIR=... -DWORK_DIR=... -DSOURCE_DIR=... -DLIBDIR=... -DDATADIR=...
#         -DCXX=... [-DCXX_FLAGS=...] [-DGENERATOR=...] [-DPYTHON=... -DPYTHON_DIR=...] -P run.cmake
foreach(var BUILD_DIR WORK_DIR SOURCE_DIR LIBDIR DATADIR CXX)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "run.cmake: ${var} is not set")
  endif()
endforeach()

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "consumer project: ${what} failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "${what}: ok")
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

set(prefix "${WORK_DIR}/prefix")
file(REMOVE_RECURSE "${WORK_DIR}")
run_step("install into ${prefix}" "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${prefix}")

set(configure "${CMAKE_COMMAND}" -S "${SOURCE_DIR}" -B "${WORK_DIR}/build" -DCMAKE_BUILD_TYPE=Release
    "-DCMAKE_CXX_COMPILER=${CXX}" "-Dsoftpinch_DIR=${prefix}/${LIBDIR}/cmake/softpinch"
    "-DCMAKE_PREFIX_PATH=${prefix}")
if(GENERATOR)
  list(APPEND configure -G "${GENERATOR}")
endif()
if(CXX_FLAGS)  # a sanitizer build: its libraries need the same runtime
  list(APPEND configure "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${CXX_FLAGS}")
endif()
run_step("configure the consumer" ${configure})
run_step("build the consumer" "${CMAKE_COMMAND}" --build "${WORK_DIR}/build")
run_step("run the consumer" "${WORK_DIR}/build/consumer" "${prefix}/${DATADIR}/softpinch/scenarios/paper.toml")
message(STATUS "${step_output}")

# The installed Python package imports from the prefix's site directory and computes.
if(PYTHON)
  run_step("import the installed Python package" "${CMAKE_COMMAND}" -E env "PYTHONPATH=${prefix}/${PYTHON_DIR}"
           "${PYTHON}" -c "import softpinch, sys; assert softpinch.__file__.startswith(sys.argv[1]), softpinch.__file__; \
d = softpinch.desired_compression(); assert d['dx_d1'] > 0; print('softpinch', softpinch.__version__, 'from', softpinch.__file__)"
           "${prefix}")
  message(STATUS "${step_output}")
endif()
