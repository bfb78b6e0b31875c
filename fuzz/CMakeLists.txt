# libFuzzer targets, one per parser of user files (issue: hardening). Built only with
# -DMOTHER_FUZZ=ON and clang, into their own build folder: scripts/fuzz.sh does both.
set(MOTHER_FUZZ_TARGETS
  recording:mother_capture jpeg:mother_capture rig:mother_calib layout:mother_calib
  model:mother_model points:mother_model truth:mother_model labels:mother_speech
  coartic:mother_speech csv:mother_render scene:mother_sim)
foreach(entry ${MOTHER_FUZZ_TARGETS})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 lib)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE ${lib})
  if(name STREQUAL "labels" OR name STREQUAL "csv")
    target_link_libraries(fuzz_${name} PRIVATE mother_speech)
  endif()
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
endforeach()
