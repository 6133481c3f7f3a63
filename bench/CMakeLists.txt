find_package(benchmark REQUIRED)
file(GLOB ANPC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(anpc_bench ${ANPC_BENCH_SOURCES})
target_link_libraries(anpc_bench PRIVATE anpc::anpc anpc_options benchmark::benchmark
                                         benchmark::benchmark_main)
set_target_properties(anpc_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
