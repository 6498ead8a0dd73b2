grasp_add_test(grasp_client_test
  SOURCES
    cli_test.cpp
  DEPS grasp::client)
# The end-to-end test runs the real program.
add_dependencies(grasp_client_test graspctl)
target_compile_definitions(grasp_client_test PRIVATE GRASPCTL_PATH="$<TARGET_FILE:graspctl>")
