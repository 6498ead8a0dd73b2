# cmake --install: grasp::client (the HTTP client) with grasp::problem and their headers, graspctl,
# and the CMake package graspclient (find_package(graspclient); target grasp::client).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(GRASP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/graspclient)
set_target_properties(grasp_problem PROPERTIES EXPORT_NAME problem)
set_target_properties(grasp_client PROPERTIES EXPORT_NAME client)
install(TARGETS grasp_problem grasp_client EXPORT graspclientTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${PROJECT_SOURCE_DIR}/client/include/grasp/client/client.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/grasp/client)
install(FILES ${PROJECT_SOURCE_DIR}/api/include/grasp/api/problem.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/grasp/api)
install(FILES ${PROJECT_SOURCE_DIR}/core/include/grasp/core/status.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/grasp/core)
install(TARGETS graspctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT graspclientTargets NAMESPACE grasp:: DESTINATION ${GRASP_CMAKE_DIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/graspclientConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/graspclientConfig.cmake INSTALL_DESTINATION ${GRASP_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/graspclientConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/graspclientConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/graspclientConfigVersion.cmake
  DESTINATION ${GRASP_CMAKE_DIR})
