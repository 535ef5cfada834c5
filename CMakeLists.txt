cmake_minimum_required(VERSION 3.25)
project(avdet VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Tests and benchmarks are built only when avdet is the top-level project.
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(AVDET_MASTER_PROJECT ON)
else()
  set(AVDET_MASTER_PROJECT OFF)
endif()
option(AVDET_BUILD_TESTS "Build the GoogleTest suite" ${AVDET_MASTER_PROJECT})
option(AVDET_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${AVDET_MASTER_PROJECT})
option(AVDET_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AVDET_FUZZ "Build the libFuzzer targets in fuzz/ (clang; implies the sanitizers)" OFF)
# simdjson's On Demand parser is compiled for the target's instruction set
# (without it, its scalar fallback): avdet is built for the machine it runs on.
option(AVDET_NATIVE "Compile for this machine's CPU (-march=native)" ON)

# Every sanitizer report is fatal (-fno-sanitize-recover), so that a test or
# a fuzz input that triggers one fails.
if(AVDET_SANITIZE OR AVDET_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()
if(AVDET_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "AVDET_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(AVDET_NATIVE)
  add_compile_options(-march=native)
endif()
# No fused multiply-add contraction: IoU and AP agree bit for bit with the
# reference evaluators only when every operation rounds as written.
add_compile_options(-Wall -Wextra -Wpedantic -ffp-contract=off)

# Sources live in src/<concern>/; they are included as "avdet/<concern>/x.h".
set(AVDET_INCLUDE_ROOT ${CMAKE_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${AVDET_INCLUDE_ROOT})
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/src ${AVDET_INCLUDE_ROOT}/avdet SYMBOLIC)

find_package(nlohmann_json 3.10 REQUIRED)
find_package(pugixml REQUIRED)
find_package(simdjson REQUIRED)
find_package(CLI11 REQUIRED)
find_path(DLIB_INCLUDE_DIR dlib/optimization/max_cost_assignment.h REQUIRED)
find_package(Threads REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(JPEG REQUIRED)
find_package(PNG REQUIRED)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the media module links the static libraries

# OpenCV: Debian's per-module packages ship no CMake config, so find each
# module's library and make an OpenCV::<module> target.
find_path(OpenCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
foreach(module core imgproc imgcodecs video videoio dnn calib3d optflow)
  find_library(OpenCV_${module}_LIBRARY NAMES opencv_${module} REQUIRED)
  add_library(OpenCV::${module} UNKNOWN IMPORTED)
  set_target_properties(OpenCV::${module} PROPERTIES
    IMPORTED_LOCATION ${OpenCV_${module}_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES ${OpenCV_INCLUDE_DIR})
endforeach()
find_package(PkgConfig REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
add_library(SndFile::sndfile ALIAS PkgConfig::SNDFILE)
pkg_check_modules(PLPLOT REQUIRED IMPORTED_TARGET plplot)
pkg_check_modules(EXIF REQUIRED IMPORTED_TARGET libexif)

add_subdirectory(src)

if(AVDET_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(AVDET_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(AVDET_FUZZ)
  add_subdirectory(fuzz)
endif()
