# mother_calib: AprilTag detection on both views, mirror-rig calibration, the `Rig` type and the
# bite-plane target (layout, printing). Uses only capture/ (never sim/, model/, render/, tracker/).
find_package(Ceres REQUIRED)
file(GLOB CALIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mother_calib STATIC ${CALIB_SOURCES})
target_include_directories(mother_calib PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(mother_calib
  PUBLIC mother_base mother_capture Eigen3::Eigen opencv_core opencv_calib3d
  PRIVATE apriltag::apriltag Ceres::ceres yaml-cpp nlohmann_json::nlohmann_json opencv_imgproc
          opencv_imgcodecs)
