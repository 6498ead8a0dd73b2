# The Redis tests start Debian's /usr/bin/redis-server on a free loopback port (skipped without
# it); plan_answer_test runs the graspd program and speaks HTTP to it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
pkg_check_modules(HIREDIS REQUIRED IMPORTED_TARGET hiredis)
find_package(ZLIB REQUIRED)
find_package(spdlog REQUIRED)

grasp_add_test(grasp_server_test
  SOURCES
    config_test.cpp
    connection_watchdog_test.cpp
    content_type_test.cpp
    entity_tag_test.cpp
    event_log_test.cpp
    fair_server_test.cpp
    gzip_splice_test.cpp
    metrics_test.cpp
    plan_answer_test.cpp
    redis_cache_test.cpp
    request_id_test.cpp
    result_cache_test.cpp
    route_table_test.cpp
    token_compare_test.cpp
    worker_pool_test.cpp
  DEPS grasp::server PkgConfig::HTTPLIB PkgConfig::HIREDIS ZLIB::ZLIB spdlog::spdlog
    Threads::Threads)
target_compile_definitions(grasp_server_test PRIVATE GRASPD_PATH="$<TARGET_FILE:graspd>"
  GRASP_OPENAPI_PATH="${PROJECT_SOURCE_DIR}/server/openapi.json")
add_dependencies(grasp_server_test graspd)
# The headers under server/src (redis_cache.h, connection_watchdog.h, ...) are
# private headers of grasp::server.
target_include_directories(grasp_server_test PRIVATE ${PROJECT_SOURCE_DIR}/server/src)
# plan_answer_test starts graspd and redis-server with tests/support's harness (live_server.h).
target_include_directories(grasp_server_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(grasp_server_test PRIVATE grasp::cli)
# GCC 12 with the sanitizers reports std::regex's own std::function members as maybe-uninitialized
# (a false positive inside <regex>, GCC bug 105562); these tests match text with std::regex.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(event_log_test.cpp metrics_test.cpp route_table_test.cpp
    TARGET_DIRECTORY grasp_server_test PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()

# The similar-part cache over real HTTP with camera-like captures of MPEG-7 silhouettes (skipped
# without ../shared/data/mpeg7) and a real Redis (skipped without redis-server).
grasp_add_test(grasp_similar_cache_test
  SOURCES similar_cache_test.cpp
  DEPS grasp::cli grasp_camera_capture opencv::imgcodecs PkgConfig::HTTPLIB PkgConfig::HIREDIS
    Threads::Threads)
target_compile_definitions(grasp_similar_cache_test PRIVATE GRASPD_PATH="$<TARGET_FILE:graspd>"
                                                            GRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(grasp_similar_cache_test graspd)
target_include_directories(grasp_similar_cache_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
