# FindOpenCVParts: imported targets opencv::core, opencv::imgproc, opencv::imgcodecs.
#
# Debian 12 ships OpenCV's CMake package (OpenCVConfig.cmake) only with the full libopencv-dev;
# graspd installs just libopencv-{core,imgproc,imgcodecs}-dev. This module uses the config
# package when one exists and otherwise finds the headers (opencv4/opencv2/core.hpp) and the
# three libraries itself. Include directories of imported targets are SYSTEM for consumers, so
# OpenCV's headers do not trip graspd's warnings.
#
# Sets OpenCVParts_FOUND, OpenCVParts_INCLUDE_DIR, OpenCVParts_VERSION.
include(FindPackageHandleStandardArgs)

set(_opencv_parts core imgproc imgcodecs)

if(NOT TARGET opencv::core)
  find_package(OpenCV QUIET CONFIG COMPONENTS ${_opencv_parts})
  if(OpenCV_FOUND)
    foreach(part IN LISTS _opencv_parts)
      add_library(opencv::${part} INTERFACE IMPORTED GLOBAL)
      target_link_libraries(opencv::${part} INTERFACE opencv_${part})
    endforeach()
    set(OpenCVParts_INCLUDE_DIR "${OpenCV_INCLUDE_DIRS}")
    set(OpenCVParts_VERSION "${OpenCV_VERSION}")
  else()
    find_path(OpenCVParts_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
    foreach(part IN LISTS _opencv_parts)
      find_library(OpenCVParts_${part}_LIBRARY NAMES opencv_${part})
    endforeach()
    if(OpenCVParts_INCLUDE_DIR AND EXISTS "${OpenCVParts_INCLUDE_DIR}/opencv2/core/version.hpp")
      file(STRINGS "${OpenCVParts_INCLUDE_DIR}/opencv2/core/version.hpp" _opencv_version_lines
           REGEX "#define CV_VERSION_(MAJOR|MINOR|REVISION) ")
      foreach(line IN LISTS _opencv_version_lines)
        if(line MATCHES "CV_VERSION_(MAJOR|MINOR|REVISION) +([0-9]+)")
          set(_opencv_${CMAKE_MATCH_1} ${CMAKE_MATCH_2})
        endif()
      endforeach()
      set(OpenCVParts_VERSION "${_opencv_MAJOR}.${_opencv_MINOR}.${_opencv_REVISION}")
    endif()
    find_package_handle_standard_args(OpenCVParts
      REQUIRED_VARS OpenCVParts_INCLUDE_DIR OpenCVParts_core_LIBRARY OpenCVParts_imgproc_LIBRARY
                    OpenCVParts_imgcodecs_LIBRARY
      VERSION_VAR OpenCVParts_VERSION)
    if(OpenCVParts_FOUND)
      foreach(part IN LISTS _opencv_parts)
        add_library(opencv::${part} UNKNOWN IMPORTED GLOBAL)
        set_target_properties(opencv::${part} PROPERTIES
          IMPORTED_LOCATION "${OpenCVParts_${part}_LIBRARY}"
          INTERFACE_INCLUDE_DIRECTORIES "${OpenCVParts_INCLUDE_DIR}")
      endforeach()
      set_target_properties(opencv::imgproc PROPERTIES INTERFACE_LINK_LIBRARIES opencv::core)
      set_target_properties(opencv::imgcodecs PROPERTIES
        INTERFACE_LINK_LIBRARIES "opencv::imgproc;opencv::core")
    endif()
    mark_as_advanced(OpenCVParts_INCLUDE_DIR OpenCVParts_core_LIBRARY OpenCVParts_imgproc_LIBRARY
                     OpenCVParts_imgcodecs_LIBRARY)
  endif()
endif()

if(TARGET opencv::core)
  set(OpenCVParts_FOUND TRUE)
endif()
