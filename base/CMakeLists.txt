# mother_base: what every room shares — the error type (Status), file readers whose errors
# name the file, clocks. Depends on nothing of ours; every room may use it.
file(GLOB BASE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mother_base STATIC ${BASE_SOURCES})
target_include_directories(mother_base PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(mother_base PUBLIC yaml-cpp nlohmann_json::nlohmann_json)
