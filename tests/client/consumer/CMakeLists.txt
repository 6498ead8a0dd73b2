# A project outside graspd that uses the installed package (tests/client/install_test.cmake).
cmake_minimum_required(VERSION 3.25)
project(graspclient_consumer LANGUAGES CXX)
find_package(graspclient 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE grasp::client)
