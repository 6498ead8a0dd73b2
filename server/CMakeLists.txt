# grasp::server -- graspd, the HTTP service: routes, worker pool, results cache, metrics, config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(spdlog REQUIRED)

# server/openapi.json, embedded at build time (GET /openapi.json serves it byte for byte).
set(GRASP_OPENAPI_CPP ${CMAKE_CURRENT_BINARY_DIR}/openapi_embed.cpp)
add_custom_command(
  OUTPUT ${GRASP_OPENAPI_CPP}
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/openapi.json -DOUT=${GRASP_OPENAPI_CPP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_openapi.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/openapi.json ${CMAKE_CURRENT_SOURCE_DIR}/embed_openapi.cmake
  COMMENT "Embedding server/openapi.json"
  VERBATIM)

grasp_add_library(grasp_server ALIAS grasp::server
  SOURCES
    src/app.cpp
    src/config.cpp
    src/event_log.cpp
    src/http_util.cpp
    src/metrics.cpp
    src/result_cache.cpp
    src/routes.cpp
    src/server.cpp
    src/worker_pool.cpp
    ${GRASP_OPENAPI_CPP}
  PUBLIC_DEPS grasp::api
  PRIVATE_DEPS PkgConfig::HTTPLIB spdlog::spdlog Threads::Threads)
target_include_directories(grasp_server PRIVATE src)
target_compile_definitions(grasp_server PRIVATE GRASPD_VERSION="${PROJECT_VERSION}")

add_executable(graspd src/main.cpp)
target_link_libraries(graspd PRIVATE grasp::server)
grasp_warnings(graspd)
