# mother_render: textures (capture, morphing, 5-texture blending), the CPU synthesis the tracker
# differentiates, and the GLFW/OpenGL avatar window and offscreen renderer. Uses model/ (and
# through it calib/ and capture/) — never sim/.
file(GLOB RENDER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(NOT RENDER_SOURCES)
  return()
endif()
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
find_package(glfw3 REQUIRED)
find_package(TinyGLTF REQUIRED)  # Debian's libtinygltf-dev: a shared library, no stb/json needed
add_library(mother_render STATIC ${RENDER_SOURCES})
target_include_directories(mother_render PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(mother_render
  PUBLIC mother_base mother_model Eigen3::Eigen opencv_core
  PRIVATE opencv_imgproc opencv_imgcodecs yaml-cpp nlohmann_json::nlohmann_json Threads::Threads
          PkgConfig::EPOXY glfw PkgConfig::LIBAV TinyGLTF::TinyGLTF)
