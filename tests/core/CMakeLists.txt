grasp_add_test(grasp_core_test
  SOURCES
    clearance_test.cpp
    closure_test.cpp
    generator_test.cpp
    geometry_test.cpp
    hand_test.cpp
    obstacles_test.cpp
    outline_test.cpp
    quality_test.cpp
    raster_test.cpp
    refine_test.cpp
    search_test.cpp
    curve_hash_test.cpp
    shape_match_test.cpp
  DEPS grasp::core Threads::Threads)
# clearance_test.cpp tests a private header of the core.
target_include_directories(grasp_core_test PRIVATE ${PROJECT_SOURCE_DIR}/core/src)
