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

