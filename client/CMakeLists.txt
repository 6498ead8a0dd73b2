# grasp::client -- graspctl's logic (command line, local thread executor, text output) and the
# graspctl program itself.
grasp_add_library(grasp_client ALIAS grasp::client
  SOURCES
    src/cli.cpp
    src/executor.cpp
    src/format.cpp
  PUBLIC_DEPS grasp::api
  PRIVATE_DEPS Threads::Threads)

add_executable(graspctl src/graspctl.cpp)
target_link_libraries(graspctl PRIVATE grasp::client)
grasp_warnings(graspctl)
