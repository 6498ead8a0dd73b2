# grasp::client -- grasp::Client, the HTTP client (cpp-httplib kept private); it needs only the
# problem details (grasp::problem), so a program that just calls graspd links no planner, no
# OpenCV and no qhull. The installed package (cmake/install.cmake) is this target.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
grasp_add_library(grasp_client ALIAS grasp::client
  SOURCES src/client.cpp
  PUBLIC_DEPS grasp::problem nlohmann_json::nlohmann_json
  PRIVATE_DEPS PkgConfig::HTTPLIB Threads::Threads)

# grasp::cli -- graspctl's logic (command line, local thread executor, text output, pictures)
# and the graspctl program itself.
# graspctl's command line (src/cli_options.cpp): Debian's libcli11-dev (2.1.2), header-only.
find_package(CLI11 CONFIG REQUIRED)
add_library(grasp_cli
  src/cli.cpp
  src/cli_batch.cpp
  src/cli_hand.cpp
  src/cli_health.cpp
  src/cli_help.cpp
  src/cli_io.cpp
  src/cli_options.cpp
  src/cli_outcome.cpp
  src/cli_plan.cpp
  src/cli_render.cpp
  src/executor.cpp
  src/format.cpp)
add_library(grasp::cli ALIAS grasp_cli)
target_include_directories(grasp_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(grasp_cli PUBLIC grasp::client grasp::api grasp::vision grasp::render
  PRIVATE CLI11::CLI11 Threads::Threads)
grasp_warnings(grasp_cli)

add_executable(graspctl src/graspctl.cpp)
target_link_libraries(graspctl PRIVATE grasp::cli)
grasp_warnings(graspctl)

include(cmake/install.cmake)
