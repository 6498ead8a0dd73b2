grasp_add_library(grasp_core ALIAS grasp::core
  SOURCES
    src/clearance.cpp
    src/closure.cpp
    src/counter_fast.cpp
    src/counter_literal.cpp
    src/free_space_search.cpp
    src/generator.cpp
    src/geometry.cpp
    src/hand.cpp
    src/obstacles.cpp
    src/outline.cpp
    src/quality.cpp
    src/raster.cpp
    src/refine.cpp
    src/search.cpp
    src/shape_match.cpp)

find_package(PkgConfig REQUIRED)
pkg_check_modules(QHULL REQUIRED IMPORTED_TARGET qhull_r)
target_link_libraries(grasp_core PRIVATE PkgConfig::QHULL)
