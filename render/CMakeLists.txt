# grasp::render -- pictures out: a grasp, its Q curve, a sheet of grasps, a scene and the force
# space, as SVG (text) and PNG (OpenCV's core, imgproc and imgcodecs, kept private).
find_package(OpenCVParts REQUIRED)
grasp_add_library(grasp_render ALIAS grasp::render
  SOURCES
    src/pictures.cpp
    src/render_png.cpp
    src/render_scene.cpp
    src/render_svg.cpp
  PUBLIC_DEPS grasp::api
  PRIVATE_DEPS opencv::core opencv::imgproc opencv::imgcodecs)
