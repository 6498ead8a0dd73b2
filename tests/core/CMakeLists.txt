grasp_add_test(grasp_core_test
  SOURCES
    closure_test.cpp
    generator_test.cpp
    geometry_test.cpp
    hand_test.cpp
    quality_test.cpp
    raster_test.cpp
    search_test.cpp
  DEPS grasp::core Threads::Threads)
