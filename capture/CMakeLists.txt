# mother_capture: frames from V4L2 / libcamera / recordings / the fake V4L2 device, Matroska
# recordings, decoding, mirror split, capture thread.
file(GLOB CAPTURE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# libcamera backend: capture/libcamera_*.cpp when pkg-config finds libcamera, otherwise
# capture/no_libcamera.cpp (the same functions, reporting the backend missing).
list(FILTER CAPTURE_SOURCES EXCLUDE REGEX "/(libcamera_[^/]*|no_libcamera)\\.cpp$")
if(LIBCAMERA_FOUND)
  file(GLOB LIBCAMERA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/libcamera_*.cpp)
  list(APPEND CAPTURE_SOURCES ${LIBCAMERA_SOURCES})
else()
  list(APPEND CAPTURE_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/no_libcamera.cpp)
endif()
add_library(mother_capture STATIC ${CAPTURE_SOURCES})
target_include_directories(mother_capture PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(mother_capture
  PUBLIC mother_base opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs JPEG::JPEG PkgConfig::LIBAV Threads::Threads)
if(LIBCAMERA_FOUND)
  target_link_libraries(mother_capture PRIVATE PkgConfig::LIBCAMERA)
  target_compile_definitions(mother_capture PUBLIC MOTHER_HAVE_LIBCAMERA=1)
endif()
