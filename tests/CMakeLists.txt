find_package(GTest REQUIRED)

# Shared test helpers (finite differences, Eigen-aware assertions, allocation counting).
add_library(anpc_test_support INTERFACE)
target_include_directories(anpc_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)

# One precompiled header for every test file: GoogleTest, Eigen, nlohmann/json and the standard
# library are parsed once, not once in each of the test files, whose compiling is most of a
# build from scratch (twice in CI: the Release and the sanitizer build).
set(ANPC_TEST_DEFINITIONS ANPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                          ANPC_EXAMPLES_DIR="${PROJECT_BINARY_DIR}/examples")
if(TARGET anpc_cli)
  list(APPEND ANPC_TEST_DEFINITIONS ANPC_CLI="$<TARGET_FILE:anpc_cli>")
endif()
# A test whose table of whole runs the Release build checks in full may run part of it here.
if(ANPC_SANITIZE)
  list(APPEND ANPC_TEST_DEFINITIONS ANPC_SANITIZED=1)
endif()
add_library(anpc_test_pch STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/pch.cpp)
target_link_libraries(anpc_test_pch PRIVATE anpc::anpc anpc_test_support anpc_options GTest::gtest)
if(TARGET anpc_cli_lib)
  target_link_libraries(anpc_test_pch PRIVATE anpc_cli_lib)
endif()
target_compile_definitions(anpc_test_pch PRIVATE ${ANPC_TEST_DEFINITIONS})
# GCC 12 reports -Wstringop-overflow and -Warray-bounds falsely on std::string concatenation once
# <string> comes from the precompiled header (the GCC bug 105329 that -Wno-restrict answers in
# the top-level CMakeLists.txt). The tests that reuse the header are compiled with its options.
set(ANPC_TEST_OPTIONS "")
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  set(ANPC_TEST_OPTIONS -Wno-stringop-overflow -Wno-array-bounds)
endif()
target_compile_options(anpc_test_pch PRIVATE ${ANPC_TEST_OPTIONS})
target_precompile_headers(anpc_test_pch PRIVATE <gtest/gtest.h> <Eigen/Dense>
                          <nlohmann/json.hpp> <algorithm> <cmath> <filesystem> <map> <memory>
                          <sstream> <string> <vector>)

# What every test runs with; under the sanitizers, the leaks of libraries not ours suppressed.
set(ANPC_TEST_ENVIRONMENT "ANPC_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
if(ANPC_SANITIZE)
  list(APPEND ANPC_TEST_ENVIRONMENT
       "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/support/lsan.supp")
endif()

# One executable per test file: tests/<part>/<name>_test.cpp -> test_<part>_<name>.
file(GLOB_RECURSE ANPC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
# tests/peers needs the other solvers (cmake/AnpcPeers.cmake), built when they are found.
if(NOT ANPC_HAVE_PEERS)
  list(FILTER ANPC_TEST_SOURCES EXCLUDE REGEX "/peers/[^/]*_test\\.cpp$")
endif()
# Under the sanitizers, the end-to-end tests that train networks for many whole runs (a study, a
# sweep, every scenario twice, two MuJoCo runs, the headline figures) and the other solvers'
# comparison repeat what the unit and the other CLI tests cover, at five to ten times their
# Release time (the round trip 291 s, the peers 125 s): they run in the Release build only.
if(ANPC_SANITIZE)
  list(FILTER ANPC_TEST_SOURCES EXCLUDE REGEX
       "/(cli/(scenario_round_trip|sweep|batch|mujoco)|recipe/(headline|change_detector)|peers/solvers)_test\\.cpp$")
endif()
foreach(src ${ANPC_TEST_SOURCES})
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${src})
  string(REGEX REPLACE "\\.cpp$" "" name ${rel})
  string(REPLACE "/" "_" name ${name})
  add_executable(test_${name} ${src})
  target_link_libraries(test_${name} PRIVATE anpc::anpc anpc_test_support anpc_options GTest::gtest
                                             GTest::gtest_main)
  if(TARGET anpc_cli_lib)
    target_link_libraries(test_${name} PRIVATE anpc_cli_lib)
  endif()
  if(name MATCHES "^peers_")
    target_link_libraries(test_${name} PRIVATE anpc_peers)
  endif()
  target_compile_definitions(test_${name} PRIVATE ${ANPC_TEST_DEFINITIONS})
  target_compile_options(test_${name} PRIVATE ${ANPC_TEST_OPTIONS})
  target_precompile_headers(test_${name} REUSE_FROM anpc_test_pch)
  # One ctest entry per executable, not per test case: the suites that train a network in
  # SetUpTestSuite (the feedforward, the identifier, track) then train it once, not once per
  # case. Per case, that training was most of the suite's time (about 11 s a case in Release,
  # several times more under the sanitizers).
  add_test(NAME test_${name} COMMAND test_${name})
  set_tests_properties(test_${name} PROPERTIES ENVIRONMENT "${ANPC_TEST_ENVIRONMENT}" TIMEOUT 1800)
endforeach()

# The test of the report's pictures decodes them with libpng, as the tool encodes them.
if(TARGET test_report_mujoco_frames_test)
  find_package(PNG REQUIRED)
  target_link_libraries(test_report_mujoco_frames_test PRIVATE PNG::PNG)
endif()

# GCC 12 reports -Wmaybe-uninitialized inside <regex> when it inlines std::function at -O1 (the
# sanitizer build), a false positive in the standard library's own code (GCC bug 105562).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/docs/standalone_test.cpp
                              PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()

# Every public header compiles on its own includes (the library is compiled in unity batches,
# which would hide a missing include).
add_test(NAME test_headers_compile_alone
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check-headers.sh ${CMAKE_CXX_COMPILER}
                 "$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>")
set_tests_properties(test_headers_compile_alone PROPERTIES TIMEOUT 600)

# The layering: no include goes up or sideways between the library's parts, the library
# includes nothing of the tool, and the tool's io/, plot/, report/ and cli/ keep their order
# (scripts/check_layers.py; its self-test makes sure an upward include fails).
# Any python3 runs it (the standard library only); python/CMakeLists.txt picks the module's own.
find_program(ANPC_SCRIPT_PYTHON NAMES python3)
if(ANPC_SCRIPT_PYTHON)
  add_test(NAME test_layers COMMAND ${ANPC_SCRIPT_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/check_layers.py
                                    ${PROJECT_SOURCE_DIR})
  add_test(NAME test_layers_self_test
           COMMAND ${ANPC_SCRIPT_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/check_layers.py --self-test)
endif()

# The study on a single-node Slurm cluster the test starts and stops (needs root; 77 = skipped).
if(TARGET anpc_cli)
  add_test(NAME test_slurm_study COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_study_test.sh
                                         $<TARGET_FILE:anpc_cli>)
  set_tests_properties(test_slurm_study PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()
