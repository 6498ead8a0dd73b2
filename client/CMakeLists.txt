# grasp::client -- graspctl's logic (command line, local thread executor, text output) and the
# graspctl program itself, and grasp::Client (HTTP, cpp-httplib kept private).
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
grasp_add_library(grasp_client ALIAS grasp::client
  SOURCES
    src/cli.cpp
    src/client.cpp
    src/executor.cpp
    src/format.cpp
  PUBLIC_DEPS grasp::api
  PRIVATE_DEPS PkgConfig::HTTPLIB Threads::Threads)

add_executable(graspctl src/graspctl.cpp)
target_link_libraries(graspctl PRIVATE grasp::client)
grasp_warnings(graspctl)

include(cmake/install.cmake)
