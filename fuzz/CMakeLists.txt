# libFuzzer targets of the readers of user files: fuzz/<name>_fuzz.cpp -> fuzz_<name>, each with
# its seed corpus in fuzz/corpus/<name>/. Built only when ANPC_BUILD_FUZZ is on, with clang++
# (fuzz/README.md, `make fuzz`).
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Libcsv REQUIRED)

# The readers and what they need, not the whole command-line tool: a shorter build.
file(GLOB ANPC_FUZZ_READERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/io/*.cpp)
add_library(anpc_fuzz_readers STATIC ${ANPC_FUZZ_READERS}
                                     ${PROJECT_SOURCE_DIR}/apps/tool/controller_spec.cpp)
target_include_directories(anpc_fuzz_readers PUBLIC ${PROJECT_SOURCE_DIR}/apps)
target_link_libraries(anpc_fuzz_readers PUBLIC anpc::anpc yaml-cpp nlohmann_json::nlohmann_json
                                               PRIVATE anpc_options Libcsv::csv)
target_compile_options(anpc_fuzz_readers PRIVATE -O1)

file(GLOB ANPC_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(src ${ANPC_FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "_fuzz$" "" name ${name})
  add_executable(fuzz_${name} ${src})
  target_link_libraries(fuzz_${name} PRIVATE anpc_fuzz_readers anpc_options)
  target_compile_options(fuzz_${name} PRIVATE -O1)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
