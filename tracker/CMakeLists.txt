# mother_tracker: analysis-by-synthesis per frame in its own thread (seed and Gauss–Newton
# methods), loss detection and recovery, and the outputs (CSV, JSON lines, VMC over OSC).
# Uses render/ (CPU synthesis) and everything below it.
file(GLOB TRACKER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT TRACKER_SOURCES)
  return()
endif()
pkg_check_modules(LIBLO REQUIRED IMPORTED_TARGET liblo)
add_library(mother_tracker STATIC ${TRACKER_SOURCES})
target_include_directories(mother_tracker PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(mother_tracker
  PUBLIC mother_base mother_render mother_landmarks Eigen3::Eigen opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs opencv_objdetect nlohmann_json::nlohmann_json
          Threads::Threads PkgConfig::LIBLO)
