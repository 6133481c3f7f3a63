cmake_minimum_required(VERSION 3.25)
project(anpc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ANPC_WERROR "Treat warnings as errors" OFF)
option(ANPC_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(ANPC_BUILD_TESTS "Build the tests" ON)
option(ANPC_BUILD_BENCH "Build the benchmarks" ON)
option(ANPC_BUILD_APPS "Build the command-line tool" ON)
option(ANPC_BUILD_FUZZ "Build the libFuzzer targets of the file readers (clang++ only)" OFF)
# The library and the tool's library are compiled in batches of eight files (a unity build):
# each batch parses Eigen, CLI11, nlohmann/json and yaml-cpp once and compiles their inline
# functions once, which halves the tool's build from scratch (3 min 34 s to 2 min 11 s on two
# cores; docs/performance.md). The results are bit-identical. `make test-asan` builds file by
# file, so that every file still compiles on its own includes.
option(ANPC_UNITY_BUILD "Compile the library and the tool in batches (unity build)" ON)
set(ANPC_UNITY_BATCH_SIZE 8)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)  # Find modules of our own (FindLibcsv)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# The physics-engine plant (include/anpc/plant/mujoco_plant.hpp): Debian's libmujoco-dev.
find_package(mujoco 2.2 REQUIRED)

# Warnings and sanitizers go on every target of ours through this interface library.
add_library(anpc_options INTERFACE)
target_compile_options(anpc_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion)
# GCC 12 reports -Wrestrict falsely on std::string concatenation at -O2 (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(anpc_options INTERFACE -Wno-restrict)
endif()
if(ANPC_WERROR)
  target_compile_options(anpc_options INTERFACE -Werror)
endif()
if(ANPC_SANITIZE)
  # -O1 -g1: the sanitizers with -O2 -g took 2.4 times as long to compile (72 s against 30 s for
  # tests/control/predictive_controller_test.cpp), and CI builds everything twice.
  target_compile_options(anpc_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
                         -fno-sanitize-recover=undefined -O1 -g1)
  target_link_options(anpc_options INTERFACE -fsanitize=address,undefined)
endif()
if(ANPC_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ANPC_BUILD_FUZZ needs clang++ (libFuzzer): configure a separate build "
                        "folder with -DCMAKE_CXX_COMPILER=clang++ (see fuzz/README.md)")
  endif()
  # Coverage for libFuzzer and the sanitizers on everything the readers run; the fuzz targets
  # themselves link -fsanitize=fuzzer (fuzz/CMakeLists.txt). The library is built without
  # optimisation (`make fuzz` configures the build type None), which compiles faster: the
  # readers, optimised (fuzz/CMakeLists.txt), spend little of their time in it. NDEBUG as in
  # the other builds: src/nn/elman.cpp has an eigen_assert that does not compile.
  target_compile_options(anpc_options INTERFACE -fsanitize=fuzzer-no-link,address,undefined
                         -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g1 -DNDEBUG)
  target_link_options(anpc_options INTERFACE -fsanitize=address,undefined)
endif()

# The library: one folder per part of the system; every .cpp under src/ belongs to it.
file(GLOB_RECURSE ANPC_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
add_library(anpc ${ANPC_SOURCES})
add_library(anpc::anpc ALIAS anpc)
target_include_directories(anpc PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
                                       $<INSTALL_INTERFACE:include>)
target_link_libraries(anpc PUBLIC Eigen3::Eigen mujoco::mujoco
                           PRIVATE $<BUILD_INTERFACE:anpc_options>)
target_compile_definitions(anpc PUBLIC ANPC_VERSION="${PROJECT_VERSION}")
set_target_properties(anpc PROPERTIES POSITION_INDEPENDENT_CODE ON UNITY_BUILD ${ANPC_UNITY_BUILD}
                                      UNITY_BUILD_BATCH_SIZE ${ANPC_UNITY_BATCH_SIZE})

if(ANPC_BUILD_APPS)
  add_subdirectory(apps)
endif()
# The Python module `anpc` (python/), an edge like the tool, whose library it links: built when
# pybind11 is found.
option(ANPC_BUILD_PYTHON "Build the Python module when pybind11 is found (needs the tool)" ON)
option(ANPC_BUILD_EXAMPLES "Build the examples" ON)
if(ANPC_BUILD_TESTS)
  enable_testing()  # before examples/, which registers one as a test
endif()
if(ANPC_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(ANPC_BUILD_TESTS OR ANPC_BUILD_BENCH)
  include(cmake/AnpcPeers.cmake)  # other solvers on the controller's problem, when found
endif()
if(ANPC_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(ANPC_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# Not under the sanitizers: an instrumented extension does not load into an uninstrumented
# python3 (the ASan runtime must come first).
if(ANPC_BUILD_PYTHON AND ANPC_BUILD_APPS AND NOT ANPC_SANITIZE)
  add_subdirectory(python)  # after tests/: its pytest files are tests of the same run
endif()
if(ANPC_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

# Install and export, so that find_package(anpc) works.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS anpc EXPORT anpcTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/anpc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT anpcTargets NAMESPACE anpc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/anpc)
configure_package_config_file(cmake/anpcConfig.cmake.in ${PROJECT_BINARY_DIR}/anpcConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/anpc)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/anpcConfigVersion.cmake
                                 COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/anpcConfig.cmake ${PROJECT_BINARY_DIR}/anpcConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/anpc)
