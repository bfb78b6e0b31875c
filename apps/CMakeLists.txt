# The `mother` program: one binary, one subcommand per cmd_*.cpp (each registers itself).
file(GLOB APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(mother ${APP_SOURCES})
target_include_directories(mother PRIVATE ${CMAKE_SOURCE_DIR})
set(MOTHER_APP_LIBS mother_base mother_capture)
foreach(lib mother_landmarks mother_calib mother_model mother_render mother_tracker mother_speech mother_sim)
  if(TARGET ${lib})
    list(APPEND MOTHER_APP_LIBS ${lib})
    string(TOUPPER ${lib} LIBU)
    target_compile_definitions(mother PRIVATE HAVE_${LIBU}=1)
  endif()
endforeach()
target_link_libraries(mother PRIVATE ${MOTHER_APP_LIBS} CLI11::CLI11 nlohmann_json::nlohmann_json
  opencv_core opencv_imgproc opencv_imgcodecs Threads::Threads)
