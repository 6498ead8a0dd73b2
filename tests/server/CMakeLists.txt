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
    event_log_test.cpp
    fair_server_test.cpp
    gzip_splice_test.cpp
    peer_watch_test.cpp
    plan_answer_test.cpp
    redis_cache_test.cpp
    result_cache_test.cpp
    worker_pool_test.cpp
  DEPS grasp::server PkgConfig::HTTPLIB PkgConfig::HIREDIS ZLIB::ZLIB spdlog::spdlog
    Threads::Threads)
target_compile_definitions(grasp_server_test PRIVATE GRASPD_PATH="$<TARGET_FILE:graspd>")
add_dependencies(grasp_server_test graspd)
# redis_cache.h, gzip_splice.h, event_log.h, peer_watch.h and the connection headers are private headers of grasp::server.
target_include_directories(grasp_server_test PRIVATE ${PROJECT_SOURCE_DIR}/server/src)
# plan_answer_test starts graspd with tests/client/graspd_process.h (which uses grasp::Client).
target_include_directories(grasp_server_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/client)
target_link_libraries(grasp_server_test PRIVATE grasp::client)
