grasp_add_test(grasp_client_test
  SOURCES
    cli_test.cpp
  DEPS grasp::cli)
# The end-to-end test runs the real program.
add_dependencies(grasp_client_test graspctl)
target_compile_definitions(grasp_client_test PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>")

# grasp::Client against the real graspd, started per suite on an ephemeral port.
grasp_add_test(grasp_client_http_test
  SOURCES
    client_test.cpp
  DEPS grasp::cli Threads::Threads)
add_dependencies(grasp_client_http_test graspd)
target_compile_definitions(grasp_client_http_test PRIVATE GRASPD_PATH="$<TARGET_FILE:graspd>")
target_include_directories(grasp_client_http_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# cmake --install to a scratch prefix, then a consumer project: find_package(graspclient).
add_test(NAME grasp_client_install
  COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK=${CMAKE_CURRENT_BINARY_DIR}/install_test "-DFLAGS=${CMAKE_CXX_FLAGS}"
    "-DLINK_FLAGS=${CMAKE_EXE_LINKER_FLAGS}" -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
set_tests_properties(grasp_client_install PROPERTIES TIMEOUT 300)
