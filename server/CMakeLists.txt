# grasp::server -- graspd, the HTTP service: routes, worker pool, results cache, metrics, config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
# The shared second cache level (--redis): Debian's libhiredis-dev (0.14.1).
pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)
find_package(spdlog REQUIRED)
find_package(ZLIB REQUIRED)  # gzip plan answers (src/gzip_splice.h)
# The command line (src/config.cpp): Debian's libcli11-dev (2.1.2), header-only.
find_package(CLI11 CONFIG REQUIRED)

# server/openapi.json, embedded at build time (GET /openapi.json serves it byte for byte).
set(GRASP_OPENAPI_CPP ${CMAKE_CURRENT_BINARY_DIR}/openapi_embed.cpp)
add_custom_command(
  OUTPUT ${GRASP_OPENAPI_CPP}
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/openapi.json -DOUT=${GRASP_OPENAPI_CPP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_openapi.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/openapi.json ${CMAKE_CURRENT_SOURCE_DIR}/embed_openapi.cmake
  COMMENT "Embedding server/openapi.json"
  VERBATIM)

# The web viewer (server/ui/), embedded at build time (GET /ui, GET /ui/<file>; docs/ui.md).
set(GRASP_UI_FILES index.html app.js style.css)
set(GRASP_UI_CPP ${CMAKE_CURRENT_BINARY_DIR}/ui_embed.cpp)
list(TRANSFORM GRASP_UI_FILES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ui/ OUTPUT_VARIABLE GRASP_UI_PATHS)
add_custom_command(
  OUTPUT ${GRASP_UI_CPP}
  COMMAND ${CMAKE_COMMAND} -DDIR=${CMAKE_CURRENT_SOURCE_DIR}/ui "-DFILES=${GRASP_UI_FILES}"
          -DTABLE=kUiFiles -DOUT=${GRASP_UI_CPP} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
  DEPENDS ${GRASP_UI_PATHS} ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
  COMMENT "Embedding server/ui/"
  VERBATIM)

# The API reference (GET /docs): server/docs/ (the page and its script, which has Redoc draw
# /openapi.json) and Redoc's own script from the @redocly/cli install that tests/openapi pins (npm
# tooling; scripts/install-deps runs npm ci there). Without it the page links /openapi.json.
set(GRASP_REDOC_JS ${PROJECT_SOURCE_DIR}/tests/openapi/node_modules/redoc/bundles/redoc.standalone.js)
set(GRASP_DOCS_DIR ${CMAKE_CURRENT_BINARY_DIR}/docs)
set(GRASP_DOCS_CPP ${CMAKE_CURRENT_BINARY_DIR}/docs_embed.cpp)
set(GRASP_DOCS_FILES index.html docs.js)
set(GRASP_DOCS_DEPENDS)
foreach(name IN LISTS GRASP_DOCS_FILES)
  configure_file(${CMAKE_CURRENT_SOURCE_DIR}/docs/${name} ${GRASP_DOCS_DIR}/${name} COPYONLY)
  list(APPEND GRASP_DOCS_DEPENDS ${GRASP_DOCS_DIR}/${name})
endforeach()
if(EXISTS ${GRASP_REDOC_JS})
  add_custom_command(
    OUTPUT ${GRASP_DOCS_DIR}/redoc.standalone.js
    COMMAND ${CMAKE_COMMAND} -DREDOC_JS=${GRASP_REDOC_JS} -DOUT=${GRASP_DOCS_DIR}/redoc.standalone.js
            -P ${CMAKE_CURRENT_SOURCE_DIR}/render_docs.cmake
    DEPENDS ${GRASP_REDOC_JS} ${CMAKE_CURRENT_SOURCE_DIR}/render_docs.cmake
    COMMENT "Redoc's script for the API reference (GET /docs)"
    VERBATIM)
  list(APPEND GRASP_DOCS_FILES redoc.standalone.js)
  list(APPEND GRASP_DOCS_DEPENDS ${GRASP_DOCS_DIR}/redoc.standalone.js)
else()
  message(STATUS "GET /docs: Redoc is not installed (scripts/install-deps): a page that links /openapi.json")
endif()
add_custom_command(
  OUTPUT ${GRASP_DOCS_CPP}
  COMMAND ${CMAKE_COMMAND} -DDIR=${GRASP_DOCS_DIR} "-DFILES=${GRASP_DOCS_FILES}"
          -DTABLE=kDocsFiles -DOUT=${GRASP_DOCS_CPP} -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
  DEPENDS ${GRASP_DOCS_DEPENDS} ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
  COMMENT "Embedding the API reference"
  VERBATIM)
# A file may pass the 64 KiB that -Wpedantic allows a string literal.
set_source_files_properties(${GRASP_UI_CPP} ${GRASP_DOCS_CPP}
  PROPERTIES COMPILE_OPTIONS -Wno-overlength-strings)

grasp_add_library(grasp_server ALIAS grasp::server
  SOURCES
    ${GRASP_OPENAPI_CPP}
    src/app.cpp
    src/cached_result.cpp
    src/client_watch.cpp
    src/config.cpp
    src/connection_watchdog.cpp
    src/content_type.cpp
    src/embedded_assets.cpp
    src/exact_bodies.cpp
    src/entity_tag.cpp
    src/event_log.cpp
    src/fair_server.cpp
    src/gzip_splice.cpp
    src/idle_connections.cpp
    src/memory_return.cpp
    src/metrics.cpp
    src/prepared_plans.cpp
    src/problem_pages.cpp
    src/redis_cache.cpp
    src/request_id.cpp
    src/result_cache.cpp
    src/route_table.cpp
    src/routes.cpp
    src/server.cpp
    src/socket_stream.cpp
    src/token_compare.cpp
    src/waiters.cpp
    src/worker_pool.cpp
    ${GRASP_UI_CPP}
    ${GRASP_DOCS_CPP}
  PUBLIC_DEPS grasp::api grasp::vision grasp::render
  PRIVATE_DEPS PkgConfig::HTTPLIB PkgConfig::HIREDIS spdlog::spdlog ZLIB::ZLIB
               CLI11::CLI11 Threads::Threads)
target_include_directories(grasp_server PRIVATE src)
target_compile_definitions(grasp_server PRIVATE GRASPD_VERSION="${PROJECT_VERSION}")

add_executable(graspd src/main.cpp)
target_link_libraries(graspd PRIVATE grasp::server)
grasp_warnings(graspd)
