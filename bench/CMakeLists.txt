find_package(benchmark REQUIRED)
file(GLOB ANPC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(ANPC_HAVE_PEERS)
  list(APPEND ANPC_BENCH_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/peers/peer_bench.cpp)
endif()
add_executable(anpc_bench ${ANPC_BENCH_SOURCES})
target_link_libraries(anpc_bench PRIVATE anpc::anpc anpc_options benchmark::benchmark
                                         benchmark::benchmark_main)
if(ANPC_HAVE_PEERS)
  target_link_libraries(anpc_bench PRIVATE anpc_peers)
endif()
set_target_properties(anpc_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# The MuJoCo benchmarks read configs/robots/paper.xml.
target_compile_definitions(anpc_bench PRIVATE ANPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
