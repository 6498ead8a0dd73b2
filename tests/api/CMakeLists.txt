grasp_add_test(grasp_api_test
  SOURCES
    base64_test.cpp
    frame_test.cpp
    media_type_test.cpp
    plan_input_test.cpp
    problem_test.cpp
    refine_mpeg7_test.cpp
    request_test.cpp
    response_test.cpp
    scene_test.cpp
    service_test.cpp
    sha256_test.cpp
  DEPS grasp::api grasp::vision grasp_camera_capture Threads::Threads)
# refine_mpeg7_test.cpp: the random local search of tests/core, MPEG-7 from beside the checkout
# (listed by tests/support's list_silhouettes).
target_include_directories(grasp_api_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
# base64_test.cpp tests an api-internal header (api/src/base64.h).
target_include_directories(grasp_api_test PRIVATE ${PROJECT_SOURCE_DIR}/api/src)
target_compile_definitions(grasp_api_test
  PRIVATE GRASP_MPEG7_DIR="${PROJECT_SOURCE_DIR}/../shared/data/mpeg7")


# grasp_clutter_test: trays of MPEG-7 parts against an independent sampled-and-climbed search
# through the evaluate contract (label slow: about a minute on 2 cores).
add_executable(grasp_clutter_test clutter_oracle_test.cpp)
target_link_libraries(grasp_clutter_test PRIVATE grasp::api grasp::vision grasp_camera_capture
                                                 Threads::Threads GTest::gtest GTest::gtest_main)
target_include_directories(grasp_clutter_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
target_compile_definitions(grasp_clutter_test
  PRIVATE GRASP_MPEG7_DIR="${PROJECT_SOURCE_DIR}/../shared/data/mpeg7")
grasp_warnings(grasp_clutter_test)
gtest_discover_tests(grasp_clutter_test DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 LABELS slow)
