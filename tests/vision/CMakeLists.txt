# grasp::vision: images in. The tests draw their images with OpenCV.
grasp_add_test(grasp_image_test
  SOURCES image_test.cpp
  DEPS grasp::vision opencv::core opencv::imgproc opencv::imgcodecs)
# The scene test reads MPEG-7 silhouettes from ../shared/data/mpeg7 beside the source tree.
target_compile_definitions(grasp_image_test PRIVATE GRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
grasp_add_test(grasp_camera_test
  SOURCES camera_test.cpp
  DEPS grasp::vision opencv::core)
