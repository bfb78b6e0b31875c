# mother_sim: the virtual rig and virtual speaker with ground truth. Links only capture's
# recording writer (mother_capture) and its own code: never model/, render/ or tracker/.
file(GLOB SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mother_sim STATIC ${SIM_SOURCES})
target_include_directories(mother_sim PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(mother_sim
  PUBLIC mother_base mother_capture Eigen3::Eigen opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs yaml-cpp nlohmann_json::nlohmann_json
          apriltag::apriltag Threads::Threads)
