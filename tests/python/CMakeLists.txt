# The Python module's tests (pytest, Debian's python3-pytest), one CTest test per file, each
# with its own scratch folder, importing the package from the build tree. The example
# notebook runs top to bottom headless (nbclient) and its plain-script twin runs too.
set(_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "SOFTPINCH_EXE=$<TARGET_FILE:softpinch>"
         "SOFTPINCH_TEST_SCENARIOS=${PROJECT_SOURCE_DIR}/tests/scenarios" "MPLBACKEND=Agg")
foreach(t api simulate analysis study threads interrupt track arguments stubs pickle)
  add_test(NAME python.${t}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   --basetemp=${CMAKE_CURRENT_BINARY_DIR}/tmp_${t} ${CMAKE_CURRENT_SOURCE_DIR}/test_${t}.py
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python.${t} PROPERTIES ENVIRONMENT "${_env}" LABELS python)
endforeach()

set(_examples ${PROJECT_SOURCE_DIR}/examples)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/notebook ${CMAKE_CURRENT_BINARY_DIR}/script)
add_test(NAME python.notebook
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_notebook.py ${_examples}/stability_map.ipynb 2
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/notebook)
add_test(NAME python.script COMMAND ${Python3_EXECUTABLE} ${_examples}/stability_map.py
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/script)
set_tests_properties(python.notebook python.script PROPERTIES ENVIRONMENT "${_env}" LABELS python)

# `pip install .` into a virtual environment (python3 -m venv --system-site-packages),
# offline and without build isolation, reusing this build tree (pyproject.toml, setup.py).
add_test(NAME python.pip_install
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/pip_install.py ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/pip_install)
set_tests_properties(python.pip_install PROPERTIES LABELS package)
