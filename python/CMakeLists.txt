# The Python module `anpc`: BUILD/python/anpc/ holds the package (__init__.py and the compiled
# _anpc extension), so that `PYTHONPATH=BUILD/python python3 -c "import anpc"` works. It links
# the tool's library (apps/), so that scenarios are read with the tool's checks and messages and
# metrics come from the same builder as metrics.json (docs/python.md).
#
# The interpreter: Python3_EXECUTABLE when given, else the first python3 on PATH that has numpy,
# else the system's: Debian's python3-numpy and python3-pytest (scripts/install-deps.sh) belong
# to /usr/bin/python3, and a python3 earlier on PATH (pyenv, a virtualenv) may lack them.
if(NOT DEFINED Python3_EXECUTABLE)
  find_program(ANPC_PYTHON_ON_PATH NAMES python3)
  foreach(candidate ${ANPC_PYTHON_ON_PATH} /usr/bin/python3)
    if(EXISTS ${candidate})
      execute_process(COMMAND ${candidate} -c "import numpy" RESULT_VARIABLE no_numpy
                      OUTPUT_QUIET ERROR_QUIET)
      if(NOT no_numpy)
        set(Python3_EXECUTABLE ${candidate})
        break()
      endif()
    endif()
  endforeach()
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "anpc: pybind11 or the Python headers not found; the Python module is not built "
                 "(scripts/install-deps.sh installs pybind11-dev)")
  return()
endif()

set(ANPC_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/anpc)
file(GLOB ANPC_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(anpc_python MODULE ${ANPC_PYTHON_SOURCES})
target_link_libraries(anpc_python PRIVATE anpc_tool anpc_options)
set_target_properties(anpc_python PROPERTIES OUTPUT_NAME _anpc LIBRARY_OUTPUT_DIRECTORY
                                                               ${ANPC_PYTHON_DIR})
# The package's Python files, copied next to the extension (configure_file re-copies on change).
file(GLOB ANPC_PYTHON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/anpc/*)
foreach(f ${ANPC_PYTHON_FILES})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${ANPC_PYTHON_DIR}/${name} COPYONLY)
endforeach()

# `cmake --install` puts the package in the prefix's site-packages (component python).
execute_process(
  COMMAND ${Python3_EXECUTABLE} -c
          "import sysconfig; print(sysconfig.get_path('platlib', 'posix_prefix', vars={'platbase': '.'}))"
  OUTPUT_VARIABLE ANPC_PYTHON_SITE OUTPUT_STRIP_TRAILING_WHITESPACE)
cmake_path(NORMAL_PATH ANPC_PYTHON_SITE)
set(ANPC_PYTHON_INSTALL_DIR ${ANPC_PYTHON_SITE}
    CACHE STRING "Where `cmake --install` puts the Python package, under the prefix")
install(TARGETS anpc_python LIBRARY DESTINATION ${ANPC_PYTHON_INSTALL_DIR}/anpc COMPONENT python)
install(FILES ${ANPC_PYTHON_FILES} DESTINATION ${ANPC_PYTHON_INSTALL_DIR}/anpc COMPONENT python)

# The pytest files, one ctest entry each, when this interpreter has pytest and numpy.
if(ANPC_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy"
                  RESULT_VARIABLE ANPC_PYTEST_MISSING OUTPUT_QUIET ERROR_QUIET)
  if(ANPC_PYTEST_MISSING)
    message(STATUS "anpc: ${Python3_EXECUTABLE} lacks pytest or numpy; the Python tests are not "
                   "registered (python3-pytest, python3-numpy)")
    return()
  endif()
  file(GLOB ANPC_PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test ${ANPC_PYTHON_TESTS})
    get_filename_component(name ${test} NAME_WE)
    add_test(NAME python_${name} COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                                         ${test})
    set_tests_properties(
      python_${name}
      PROPERTIES ENVIRONMENT
                 "PYTHONPATH=${PROJECT_BINARY_DIR}/python;ANPC_SOURCE_DIR=${PROJECT_SOURCE_DIR};ANPC_CLI=$<TARGET_FILE:anpc_cli>;ANPC_BUILD_DIR=${PROJECT_BINARY_DIR};ANPC_PYTHON_INSTALL_DIR=${ANPC_PYTHON_INSTALL_DIR}"
                 TIMEOUT 1800)
  endforeach()
  # The README's output blocks (the demo, reproduce, the Python snippet) are the tool's output.
  add_test(NAME test_readme_blocks
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/readme_blocks.py --check
                   --tool $<TARGET_FILE:anpc_cli> --pythonpath ${PROJECT_BINARY_DIR}/python
                   --python ${Python3_EXECUTABLE})
  set_tests_properties(test_readme_blocks PROPERTIES TIMEOUT 600)
  # The examples, headless, when matplotlib is there.
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import matplotlib"
                  RESULT_VARIABLE ANPC_MATPLOTLIB_MISSING OUTPUT_QUIET ERROR_QUIET)
  if(NOT ANPC_MATPLOTLIB_MISSING)
    file(GLOB ANPC_PYTHON_EXAMPLES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/python/*.py)
    foreach(example ${ANPC_PYTHON_EXAMPLES})
      get_filename_component(name ${example} NAME_WE)
      add_test(NAME python_example_${name}
               COMMAND ${Python3_EXECUTABLE} ${example} ${PROJECT_BINARY_DIR}/examples/python)
      set_tests_properties(python_example_${name}
                           PROPERTIES ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;MPLBACKEND=Agg"
                                      TIMEOUT 600)
    endforeach()
  endif()
endif()
