# mother_model: the 64 measured points per training posture (beads, lips, incisors, head pose),
# the guided PCA that turns them into the paper's 6 articulatory parameters, the mesh topology
# and the jaw kinematics, and the model file. Uses calib/ (the Rig) and capture/ only — never
# sim/: the simulator's outputs are read as files (truth JSON, labels YAML).
file(GLOB MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mother_model STATIC ${MODEL_SOURCES})
target_include_directories(mother_model PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(mother_model
  PUBLIC mother_base mother_calib Eigen3::Eigen opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs yaml-cpp nlohmann_json::nlohmann_json Threads::Threads)
