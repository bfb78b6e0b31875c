# mother_landmarks: faces and their 68 iBUG 300-W landmarks from dlib (HOG frontal detector +
# shape predictor), tracking-friendly; the measures taken on them (eye distance, inner-lip gap,
# mouth width, NME) and the .pts reader. Uses base/ and OpenCV only; dlib stays private (only
# detector.cpp includes it).
file(GLOB LANDMARKS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mother_landmarks STATIC ${LANDMARKS_SOURCES})
target_include_directories(mother_landmarks PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(mother_landmarks
  PUBLIC mother_base opencv_core
  PRIVATE opencv_imgproc dlib::dlib)
