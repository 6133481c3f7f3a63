# Other solvers on the controller's problem of one sample (bench/peers/): Ceres Solver and Ipopt,
# for the benchmarks and tests that compare them with ours. Built when both are found: the
# library anpc_peers, and ANPC_HAVE_PEERS for bench/ and tests/ (included before them).
set(ANPC_HAVE_PEERS OFF)
find_package(Ceres 2.1 QUIET)
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(IPOPT QUIET IMPORTED_TARGET GLOBAL ipopt)
endif()
if(Ceres_FOUND AND IPOPT_FOUND)
  set(ANPC_HAVE_PEERS ON)
  add_library(anpc_peers STATIC ${PROJECT_SOURCE_DIR}/bench/peers/horizon_problem.cpp
                                ${PROJECT_SOURCE_DIR}/bench/peers/neural_step.cpp
                                ${PROJECT_SOURCE_DIR}/bench/peers/peer_solvers.cpp)
  target_include_directories(anpc_peers PUBLIC ${PROJECT_SOURCE_DIR}/bench/peers)
  target_link_libraries(anpc_peers PUBLIC anpc::anpc Ceres::ceres PkgConfig::IPOPT
                        PRIVATE anpc_options)
  message(STATUS "anpc: Ceres ${Ceres_VERSION} and Ipopt ${IPOPT_VERSION} found: "
                 "BM_PeerStep and tests/peers are built")
else()
  message(STATUS "anpc: Ceres (libceres-dev) or Ipopt (coinor-libipopt-dev) not found: "
                 "no BM_PeerStep, no tests/peers")
endif()
