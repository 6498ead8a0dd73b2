grasp_add_test(grasp_api_test
  SOURCES
    request_test.cpp
    response_test.cpp
    sha256_test.cpp
  DEPS grasp::api Threads::Threads)
