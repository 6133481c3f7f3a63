find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(Libcsv REQUIRED)
# The report's pictures of a MuJoCo robot (report/mujoco_frames.cpp): libpng encodes them, OSMesa
# gives MuJoCo's renderer an OpenGL context without a display. Without OSMesa the tool builds
# and a MuJoCo run's report says it has no pictures.
find_package(PNG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA IMPORTED_TARGET osmesa)
if(NOT OSMESA_FOUND)
  message(WARNING "OSMesa (libosmesa6-dev) not found: reports of MuJoCo runs will have no "
                  "pictures of the robot")
endif()

# The tool's core, as a library that tests and the Python module call in-process: the files
# (io/), the figures (plot/), the reports (report/) and the runs and their writers (tool/). It
# does not know the command line: no CLI11.
file(GLOB_RECURSE ANPC_TOOL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/plot/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/report/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/tool/*.cpp)
# The report's page and script are asset files (report/assets/), compiled in as string literals
# (report/assets.hpp); editing one configures again.
set(ANPC_REPORT_ASSETS ${CMAKE_CURRENT_SOURCE_DIR}/report/assets/page.html
                       ${CMAKE_CURRENT_SOURCE_DIR}/report/assets/animation.js)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${ANPC_REPORT_ASSETS})
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/report/assets/page.html ANPC_REPORT_PAGE)
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/report/assets/animation.js ANPC_REPORT_SCRIPT)
configure_file(report/assets/report_assets.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp
               @ONLY)
add_library(anpc_tool STATIC ${ANPC_TOOL_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp)
target_include_directories(anpc_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(anpc_tool PUBLIC anpc::anpc yaml-cpp nlohmann_json::nlohmann_json
                                       Threads::Threads PRIVATE anpc_options)
target_link_libraries(anpc_tool PRIVATE PNG::PNG Libcsv::csv)
if(OSMESA_FOUND)
  target_link_libraries(anpc_tool PRIVATE PkgConfig::OSMESA)
  set(ANPC_HAVE_OSMESA 1)
else()
  set(ANPC_HAVE_OSMESA 0)
endif()
# The command line over it: each command's flags (cli/).
file(GLOB ANPC_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
add_library(anpc_cli_lib STATIC ${ANPC_CLI_SOURCES})
target_link_libraries(anpc_cli_lib PUBLIC anpc_tool CLI11::CLI11 PRIVATE anpc_options)

# The built-in files (configs/): found beside an installed tool, else in the source tree.
include(GNUInstallDirs)
set_source_files_properties(
  ${CMAKE_CURRENT_SOURCE_DIR}/io/builtin_files.cpp
  PROPERTIES COMPILE_DEFINITIONS
             "ANPC_SOURCE_CONFIG_DIR=\"${PROJECT_SOURCE_DIR}/configs\";ANPC_INSTALL_DATA_SUBDIR=\"${CMAKE_INSTALL_DATADIR}/anpc/configs\"")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/anpc/configs)

# OpenGL's and libpng's C headers, with their macros and setjmp, stay out of the other files'
# unity batches.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/report/mujoco_frames.cpp
                            PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON
                                       COMPILE_DEFINITIONS ANPC_HAVE_OSMESA=${ANPC_HAVE_OSMESA})
# Position-independent, as the library is, so that the Python module (python/) links the core.
foreach(target anpc_tool anpc_cli_lib)
  set_target_properties(${target} PROPERTIES UNITY_BUILD ${ANPC_UNITY_BUILD}
                                             UNITY_BUILD_BATCH_SIZE ${ANPC_UNITY_BATCH_SIZE}
                                             POSITION_INDEPENDENT_CODE ON)
endforeach()

add_executable(anpc_cli main.cpp)
target_link_libraries(anpc_cli PRIVATE anpc_cli_lib anpc_options)
set_target_properties(anpc_cli PROPERTIES OUTPUT_NAME anpc RUNTIME_OUTPUT_DIRECTORY
                                                              ${PROJECT_BINARY_DIR})
install(TARGETS anpc_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
