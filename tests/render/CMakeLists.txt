# grasp::render: pictures out, decoded again with OpenCV to check what they show.
grasp_add_test(grasp_render_test
  SOURCES render_test.cpp
  DEPS grasp::render grasp::vision opencv::core opencv::imgproc opencv::imgcodecs)
