# grasp_bench_support: what the bench programs share (support/bench_support.h: command lines,
# files, fixed-point text, percentiles).
add_library(grasp_bench_support STATIC support/bench_support.cpp)
target_include_directories(grasp_bench_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_features(grasp_bench_support PUBLIC cxx_std_20)
grasp_warnings(grasp_bench_support)

# grasp_bench: Google Benchmark timings of the core (see bench/README.md).
add_executable(grasp_bench core_bench.cpp)
# shapes.h (disc, half_disc, thread_executor) is shared with the core tests.
target_include_directories(grasp_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
target_link_libraries(grasp_bench PRIVATE grasp::core grasp::api grasp::vision grasp::render benchmark::benchmark
                                          Threads::Threads)
# The MPEG-7 median object is read from ../shared/data/mpeg7 beside the source tree.
target_compile_definitions(grasp_bench PRIVATE GRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
grasp_warnings(grasp_bench)

# Smoke run: every benchmark once (GRASP_BENCH_SMOKE=1 registers them with Iterations(1) and
# replaces the full 360-angle literal sweep by a 12-angle one); the filter also excludes the
# full literal sweep by name, should it ever be registered.
add_test(NAME bench_smoke
  COMMAND grasp_bench --benchmark_min_time=0
          "--benchmark_filter=-^BM_Sweep/(mpeg7_median/)?literal/threads:2/")
set_tests_properties(bench_smoke PROPERTIES ENVIRONMENT GRASP_BENCH_SMOKE=1 TIMEOUT 300)

# api_bench: request decoding, RESULT encoding and cache hits (the per-request work of a hit).
add_executable(api_bench api_bench.cpp)
target_include_directories(api_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
target_link_libraries(api_bench PRIVATE grasp::api grasp::vision grasp::render grasp::server benchmark::benchmark
                                        Threads::Threads)
grasp_warnings(api_bench)
add_test(NAME api_bench_smoke COMMAND api_bench --benchmark_min_time=0)
set_tests_properties(api_bench_smoke PROPERTIES ENVIRONMENT GRASP_BENCH_SMOKE=1 TIMEOUT 120)

# search_modes: warm-started against cold searches, quality and iterations (bench/README.md).
add_executable(search_modes search_modes.cpp)
target_include_directories(search_modes PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
target_link_libraries(search_modes PRIVATE grasp_bench_support grasp::api grasp::vision grasp::render grasp_camera_capture Threads::Threads)
grasp_warnings(search_modes)
# The default search.mode "fast" against "exhaustive": the quality rule on the fixtures and every
# 140th MPEG-7 silhouette (fixtures only without the folder).
add_test(NAME search_modes_rule
  COMMAND search_modes --modes --every 140 ${PROJECT_SOURCE_DIR}/../shared/data/mpeg7)
set_tests_properties(search_modes_rule PROPERTIES TIMEOUT 300)

# mpeg7_validate: every MPEG-7 silhouette through plan_image (docs/validation.md); not a test.
add_executable(mpeg7_validate mpeg7_validate.cpp)
target_link_libraries(mpeg7_validate PRIVATE grasp_bench_support grasp::api grasp::vision grasp::render grasp::cli grasp_camera_capture)
grasp_warnings(mpeg7_validate)

# robust_carry: the chosen approach carried over to moved captures of MPEG-7 silhouettes, ranked by
# Q and by q_robust (docs/validation.md); not a test.
add_executable(robust_carry robust_carry.cpp)
target_link_libraries(robust_carry PRIVATE grasp_bench_support grasp::api grasp::vision grasp::render grasp::cli grasp_camera_capture opencv::core
  opencv::imgcodecs)
grasp_warnings(robust_carry)

# q_vs_epsilon: Q against the Ferrari-Canny epsilon over the MPEG-7 set (docs/method.md); not a
# test.
add_executable(q_vs_epsilon q_vs_epsilon.cpp)
target_link_libraries(q_vs_epsilon PRIVATE grasp_bench_support grasp::api grasp::vision grasp::render grasp::cli grasp_camera_capture)
grasp_warnings(q_vs_epsilon)

# httplib_floor: cpp-httplib with graspd's connection settings and an empty handler, the floor
# under graspd's cache hits (FLOOR=1 bench/load.sh); not a test.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
add_executable(httplib_floor httplib_floor.cpp)
target_link_libraries(httplib_floor PRIVATE PkgConfig::HTTPLIB Threads::Threads)
grasp_warnings(httplib_floor)

# similar_match: the similar-part key's matches and false matches over MPEG-7 (bench/README.md,
# docs/method.md); not a test.
add_executable(similar_match similar_match.cpp)
target_link_libraries(similar_match PRIVATE grasp_bench_support grasp::api grasp::vision grasp::render grasp_camera_capture opencv::core
  opencv::imgcodecs)
grasp_warnings(similar_match)

# similar_hits: latency and graspd CPU of a similar hit against an exact hit and a cold plan, over
# loopback against a fresh graspd (bench/README.md); not a test.
add_executable(similar_hits similar_hits.cpp)
target_link_libraries(similar_hits PRIVATE grasp_bench_support grasp::api grasp::vision grasp::render grasp::cli grasp_camera_capture opencv::core
  opencv::imgcodecs PkgConfig::HTTPLIB Threads::Threads)
target_compile_definitions(similar_hits PRIVATE GRASPD_PATH="$<TARGET_FILE:graspd>")
add_dependencies(similar_hits graspd)
grasp_warnings(similar_hits)

# scene_bench: a tray of 8 MPEG-7 parts planned alone, as a scene and in the clearing order
# (bench/README.md; --svg writes docs/scene.svg); not a test.
add_executable(scene_bench scene_bench.cpp)
target_link_libraries(scene_bench PRIVATE grasp::api grasp::vision grasp::render opencv::core
  opencv::imgcodecs opencv::imgproc)
grasp_warnings(scene_bench)

# image_stage: vision::extract_object of 5 and 12 MP JPEG and PNG frames against a grey decode.
add_executable(image_stage image_stage.cpp)
target_link_libraries(image_stage PRIVATE grasp::vision opencv::core opencv::imgproc opencv::imgcodecs)
grasp_warnings(image_stage)

# clutter: fitted starts and the free-space search on a 2 x 4 tray of MPEG-7 parts, before and
# after (bench/README.md, docs/method.md); not a test.
add_executable(clutter clutter.cpp)
target_include_directories(clutter PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
target_link_libraries(clutter PRIVATE grasp_bench_support grasp::core grasp::vision grasp_camera_capture Threads::Threads)
target_compile_definitions(clutter PRIVATE GRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
grasp_warnings(clutter)
