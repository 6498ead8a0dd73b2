# cmake --install: headers of core, api and client, the three static libraries, and the CMake
# package graspclient (find_package(graspclient); target grasp::client).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(GRASP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/graspclient)
set_target_properties(grasp_core PROPERTIES EXPORT_NAME core)
set_target_properties(grasp_api PROPERTIES EXPORT_NAME api)
set_target_properties(grasp_client PROPERTIES EXPORT_NAME client)
install(TARGETS grasp_core grasp_api grasp_client EXPORT graspclientTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
foreach(dir core api client)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(TARGETS graspctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT graspclientTargets NAMESPACE grasp:: DESTINATION ${GRASP_CMAKE_DIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/graspclientConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/graspclientConfig.cmake INSTALL_DESTINATION ${GRASP_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/graspclientConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/graspclientConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/graspclientConfigVersion.cmake
              ${PROJECT_SOURCE_DIR}/cmake/FindOpenCVParts.cmake
  DESTINATION ${GRASP_CMAKE_DIR})
