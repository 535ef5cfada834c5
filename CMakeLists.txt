cmake_minimum_required(VERSION 3.25)
project(avdet VERSION 0.1.0 LANGUAGES CXX)

# C++20 comes from avdet::avdet's compile features (src/CMakeLists.txt) to
# every target that links it; no GNU extensions.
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
# Each target's sources compiled in batches of 8 as one translation unit:
# the headers they share are parsed once per batch (a clean build in about
# half the compile time). Off for an edit-compile loop that rebuilds one file.
option(AVDET_UNITY_BUILD "Compile each target's sources in batches (CMake's unity build)" ON)
set(CMAKE_UNITY_BUILD ${AVDET_UNITY_BUILD})
# lld where the compiler can use it (scripts/install-deps.sh installs it):
# the test, benchmark and module links take a fraction of GNU ld's time.
option(AVDET_LLD "Link with lld when it is installed" ON)
if(AVDET_LLD)
  include(CheckLinkerFlag)
  check_linker_flag(CXX -fuse-ld=lld AVDET_HAVE_LLD)
  if(AVDET_HAVE_LLD)
    add_link_options(-fuse-ld=lld)
  endif()
endif()
# No fused multiply-add contraction: IoU and AP agree bit for bit with the
# reference evaluators only when every operation rounds as written.
add_compile_options(-Wall -Wextra -Wpedantic -ffp-contract=off)

# Sources live in src/avdet/<concern>/, the path they are included by:
# "avdet/metrics/iou.h" is src/avdet/metrics/iou.h.

find_package(nlohmann_json 3.10 REQUIRED)
find_package(pugixml REQUIRED)
find_package(simdjson REQUIRED)
find_package(CLI11 REQUIRED)
find_path(DLIB_INCLUDE_DIR dlib/optimization/max_cost_assignment.h REQUIRED)
find_package(Threads REQUIRED)
find_package(JPEG REQUIRED)
find_package(PNG REQUIRED)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the media module links the static libraries

include(cmake/avdetDependencies.cmake)

# The reference models (src/avdet/models/, `avdet train` and `avdet
# predict`) need libtorch (Debian's libtorch-dev, CPU): built where it is
# found, and left out of the instrumented builds (libtorch is not
# instrumented, and its tests would double the sanitizer run's time).
if(NOT AVDET_SANITIZE AND NOT AVDET_FUZZ)
  find_package(Torch QUIET)
endif()
if(Torch_FOUND)
  set(AVDET_MODELS_DEFAULT ON)
else()
  set(AVDET_MODELS_DEFAULT OFF)
endif()
option(AVDET_MODELS "Build the reference models (libtorch)" ${AVDET_MODELS_DEFAULT})
if(AVDET_MODELS AND NOT Torch_FOUND)
  find_package(Torch REQUIRED)
endif()
if(AVDET_MODELS)
  # libtorch's headers are its own: included as system headers (no warnings from them).
  get_target_property(AVDET_TORCH_INCLUDES torch INTERFACE_INCLUDE_DIRECTORIES)
endif()

include(GNUInstallDirs)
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

# The Python package's extension module (python/), where Debian's
# python3-dev and pybind11-dev are present. The interpreter is the system's
# (/usr/bin/python3, whose numpy and pytest come from Debian) unless
# Python3_EXECUTABLE names another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the avdet package is built for")
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
# Not under the sanitizers: an instrumented module cannot load into an
# uninstrumented interpreter.
if(Python3_FOUND AND pybind11_FOUND AND NOT AVDET_FUZZ AND NOT AVDET_SANITIZE)
  set(AVDET_PYTHON_DEFAULT ON)
else()
  set(AVDET_PYTHON_DEFAULT OFF)
endif()
option(AVDET_PYTHON "Build the Python package's extension module (python/)" ${AVDET_PYTHON_DEFAULT})
if(AVDET_PYTHON)
  add_subdirectory(python)
endif()

# cmake --install: the libraries, their headers under include/avdet/, the
# program and its media module, and a CMake package (find_package(avdet)).
include(CMakePackageConfigHelpers)
install(TARGETS avdet avdet_media EXPORT avdetTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY src/avdet DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.h"
        PATTERN "cli" EXCLUDE)
install(TARGETS avdet_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS avdet_media_commands LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/avdet)
install(EXPORT avdetTargets NAMESPACE avdet:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/avdet)
configure_package_config_file(cmake/avdetConfig.cmake.in ${CMAKE_BINARY_DIR}/avdetConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/avdet)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/avdetConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/avdetConfig.cmake ${CMAKE_BINARY_DIR}/avdetConfigVersion.cmake
              cmake/avdetDependencies.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/avdet)
