# Each examples/<name>.cpp is a small program that links the library.
file(GLOB ANPC_EXAMPLE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${ANPC_EXAMPLE_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(example_${name} ${src})
  target_link_libraries(example_${name} PRIVATE anpc::anpc anpc_options)
  set_target_properties(example_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                   ${PROJECT_BINARY_DIR}/examples)
endforeach()

# The plant of one's own, end to end (identification on it, the recipe's run, three controllers):
# a test, so that the plant interface it implements keeps working for a user's plant.
if(ANPC_BUILD_TESTS)
  add_test(NAME example_own_plant COMMAND example_own_plant)
  set_tests_properties(example_own_plant PROPERTIES TIMEOUT 300)
endif()
