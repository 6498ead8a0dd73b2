# grasp::vision -- images in: header sniffing, decoding, the object's outline (pixel and
# sub-pixel), and plans from image bytes through grasp::api's service. OpenCV's core, imgproc and
# imgcodecs, kept private.
find_package(OpenCVParts REQUIRED)
grasp_add_library(grasp_vision ALIAS grasp::vision
  SOURCES
    src/camera.cpp
    src/image.cpp
    src/image_header.cpp
    src/subpixel_outline.cpp
  PUBLIC_DEPS grasp::api
  PRIVATE_DEPS opencv::core opencv::imgproc opencv::imgcodecs)
