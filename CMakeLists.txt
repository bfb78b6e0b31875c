cmake_minimum_required(VERSION 3.25)
project(mother VERSION 0.1 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(MOTHER_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MOTHER_BUILD_BENCH "Build the Google Benchmark programs" ON)
# libFuzzer targets for every parser (fuzz/), with ASan + UBSan: clang only, its own build
# folder, no apps/tests/bench (scripts/fuzz.sh).
option(MOTHER_FUZZ "Build the libFuzzer targets (clang; turns the rest of the build off)" OFF)
if(MOTHER_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MOTHER_FUZZ needs clang (CC=clang CXX=clang++)")
  endif()
  set(MOTHER_BUILD_TESTS OFF CACHE BOOL "" FORCE)
  set(MOTHER_BUILD_BENCH OFF CACHE BOOL "" FORCE)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# Sanitizer builds (scripts/sanitize.sh), each in its own build folder: "address" is ASan + UBSan
# (every UB check fatal, so a finding fails its test), "thread" is TSan. -O1 keeps them usable
# in time; Eigen's aligned malloc must agree with the prebuilt libceres (see
# docs/notes/hardening.md: without EIGEN_MALLOC_ALREADY_ALIGNED=1 ASan reports a bad-free inside
# Ceres' covariance on every calibration).
set(MOTHER_SANITIZE "" CACHE STRING "Sanitizer build: '' (none), 'address' (ASan+UBSan), 'thread'")
if(MOTHER_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -g -O1)
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_link_options(-fsanitize=address,undefined)
elseif(MOTHER_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -g -O1)
  add_link_options(-fsanitize=thread)
elseif(NOT MOTHER_SANITIZE STREQUAL "")
  message(FATAL_ERROR "MOTHER_SANITIZE must be '', 'address' or 'thread', not '${MOTHER_SANITIZE}'")
endif()

find_package(PkgConfig REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio objdetect)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(apriltag REQUIRED)
find_package(JPEG REQUIRED)  # libjpeg(-turbo): MJPEG coefficients (capture/jpeg_coefficients)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET libavformat libavcodec libavutil libswscale)
pkg_check_modules(LIBCAMERA IMPORTED_TARGET libcamera)

# ccache when present: several build directories share one cache (see docs/HELPERS.md).
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# Repository root, so tests and tools find fixtures/ without guessing.
add_compile_definitions(MOTHER_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# dlib (libdlib-dev): the HOG face detector and 68-point shape predictor of landmarks/. Its CMake
# config (dlib::dlib, the shared library) brings BLAS, LAPACK, libpng, libjpeg and sqlite3.
if(NOT MOTHER_FUZZ)
  find_package(dlib 19.24 REQUIRED CONFIG)
endif()

# Rooms, in dependency order: base (every room may use it), then capture <- calib <- model <-
# render <- tracker and capture <- landmarks <- tracker; speech uses model; sim uses only
# capture's recording writer and its own code; apps uses all.
foreach(room base capture landmarks calib model render tracker speech sim)
  if(MOTHER_FUZZ AND room MATCHES "^(tracker|landmarks)$")
    continue()  # no parser of their own
  endif()
  if(EXISTS ${CMAKE_SOURCE_DIR}/${room}/CMakeLists.txt)
    add_subdirectory(${room})
  endif()
endforeach()
if(MOTHER_FUZZ)
  add_subdirectory(fuzz)
else()
  add_subdirectory(apps)
endif()

if(MOTHER_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(MOTHER_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
