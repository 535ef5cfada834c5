# The imported targets avdet links that Debian's packages do not provide as
# CMake packages: OpenCV::<module> (Debian's per-module OpenCV packages ship
# no CMake config), and the pkg-config modules libsndfile, PLplot and
# libexif. Included by the build and by the installed avdetConfig.cmake, so
# that a project linking the installed libraries finds the same libraries.
include_guard(GLOBAL)

find_path(OpenCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgproc imgcodecs video videoio dnn calib3d optflow)
  if(NOT TARGET OpenCV::${module})
    find_library(OpenCV_${module}_LIBRARY NAMES opencv_${module} REQUIRED)
    add_library(OpenCV::${module} UNKNOWN IMPORTED)
    set_target_properties(OpenCV::${module} PROPERTIES
      IMPORTED_LOCATION ${OpenCV_${module}_LIBRARY}
      INTERFACE_INCLUDE_DIRECTORIES ${OpenCV_INCLUDE_DIR})
  endif()
endforeach()
find_package(PkgConfig REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
pkg_check_modules(EXIF REQUIRED IMPORTED_TARGET libexif)
pkg_check_modules(LIBYAML REQUIRED IMPORTED_TARGET yaml-0.1)
