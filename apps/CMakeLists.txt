find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# Everything the command does, as a library so that tests can call it in-process.
file(GLOB_RECURSE ANPC_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM ANPC_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(anpc_cli_lib STATIC ${ANPC_CLI_SOURCES})
target_include_directories(anpc_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(anpc_cli_lib PUBLIC anpc::anpc yaml-cpp nlohmann_json::nlohmann_json
                                          CLI11::CLI11 Threads::Threads PRIVATE anpc_options)
# Position-independent, as the library is, so that the Python module (python/) links it.
set_target_properties(anpc_cli_lib PROPERTIES UNITY_BUILD ${ANPC_UNITY_BUILD}
                                              UNITY_BUILD_BATCH_SIZE ${ANPC_UNITY_BATCH_SIZE}
                                              POSITION_INDEPENDENT_CODE ON)

add_executable(anpc_cli main.cpp)
target_link_libraries(anpc_cli PRIVATE anpc_cli_lib anpc_options)
set_target_properties(anpc_cli PROPERTIES OUTPUT_NAME anpc RUNTIME_OUTPUT_DIRECTORY
                                                              ${PROJECT_BINARY_DIR})
install(TARGETS anpc_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
