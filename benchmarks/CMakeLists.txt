# Google Benchmark suite. Results: benchmarks/run.sh writes Google Benchmark JSON with the
# commit and the CPU model in its context (benchmarks/results/).
find_package(Git QUIET)
set(SOFTPINCH_COMMIT "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE SOFTPINCH_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  execute_process(COMMAND ${GIT_EXECUTABLE} status --porcelain --untracked-files=no WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                  OUTPUT_VARIABLE _dirty OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(_dirty)
    string(APPEND SOFTPINCH_COMMIT "-dirty")
  endif()
endif()

add_library(softpinch_bench_main STATIC bench_main.cpp)
target_link_libraries(softpinch_bench_main PUBLIC benchmark::benchmark)
target_compile_definitions(softpinch_bench_main PRIVATE SOFTPINCH_COMMIT="${SOFTPINCH_COMMIT}")

# The benchmark program NAME (NAME.cpp) on LIBRARY, the highest layer it measures.
function(softpinch_add_benchmark name library)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${library} softpinch_bench_main)
endfunction()

softpinch_add_benchmark(bench_dynamics softpinch::core)
softpinch_add_benchmark(bench_stability softpinch::analysis)
softpinch_add_benchmark(bench_equilibrium softpinch::analysis)
softpinch_add_benchmark(bench_study softpinch::studies)
softpinch_add_benchmark(bench_sensitivity softpinch::studies)
softpinch_add_benchmark(bench_spin_fate softpinch::analysis)

# How far a change moves the simulated trajectories against the integrators' own error
# (trajectory_agreement.cpp, reports/performance.md). A benchmark program: run it by hand.
add_executable(trajectory_agreement trajectory_agreement.cpp)
target_link_libraries(trajectory_agreement PRIVATE softpinch::core)

# The work-precision diagram (work_precision.cpp, reports/performance.md), built only where
# Boost.Odeint and SUNDIALS CVODE are found (Debian: libboost-dev, libsundials-dev). A
# benchmark program, not a test: run it by hand.
find_package(Boost QUIET)
find_path(SOFTPINCH_CVODE_INCLUDE_DIR cvode/cvode.h)
find_library(SOFTPINCH_CVODE_LIBRARY sundials_cvode)
find_library(SOFTPINCH_NVECSERIAL_LIBRARY sundials_nvecserial)
if(Boost_FOUND AND SOFTPINCH_CVODE_INCLUDE_DIR AND SOFTPINCH_CVODE_LIBRARY AND SOFTPINCH_NVECSERIAL_LIBRARY)
  add_executable(work_precision work_precision.cpp)
  target_include_directories(work_precision PRIVATE ${SOFTPINCH_CVODE_INCLUDE_DIR})
  target_compile_options(work_precision PRIVATE -Wno-uninitialized -Wno-maybe-uninitialized)  # inside Boost.Odeint
  target_link_libraries(work_precision PRIVATE softpinch::core Boost::headers ${SOFTPINCH_CVODE_LIBRARY}
                                               ${SOFTPINCH_NVECSERIAL_LIBRARY})
  foreach(_lib sundials_sunlinsoldense sundials_sunmatrixdense sundials_sunnonlinsolfixedpoint)
    find_library(SOFTPINCH_${_lib}_LIBRARY ${_lib})
    if(SOFTPINCH_${_lib}_LIBRARY)
      target_link_libraries(work_precision PRIVATE ${SOFTPINCH_${_lib}_LIBRARY})
    endif()
  endforeach()
else()
  message(STATUS "softpinch: work_precision not built (needs Boost headers and SUNDIALS CVODE)")
endif()
