# mother_speech: Öhman's coarticulation model learned from tracked VCVs, and text → articulatory
# trajectories (espeak-ng front end: phonemes, times, audio). Uses model/ only.
file(GLOB SPEECH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT SPEECH_SOURCES)
  return()
endif()
add_library(mother_speech STATIC ${SPEECH_SOURCES})
target_include_directories(mother_speech PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(mother_speech
  PUBLIC mother_base mother_model Eigen3::Eigen
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json Threads::Threads espeak-ng PkgConfig::LIBAV)
