grasp_add_test(grasp_server_test
  SOURCES
    config_test.cpp
    result_cache_test.cpp
    worker_pool_test.cpp
  DEPS grasp::server Threads::Threads)
