# GoogleTest from Debian's source package, built for whatever the target is.
set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL SYSTEM)
# Third-party code: not held to our warning flags.
target_compile_options(gtest PRIVATE -w)
target_compile_options(gtest_main PRIVATE -w)
include(GoogleTest)

# unit: kernels and stages on generated data; run everywhere, also under qemu.
# eval: quality on ../shared/data and the CLI; host only.
function(sh_test name label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE sh_pipeline sh_synth sh_eval GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    STEREOHAND_DATA_DIR="${STEREOHAND_DATA_DIR}"
    STEREOHAND_BINARY="$<TARGET_FILE:stereohand>"
    STEREOHAND_LAB_BINARY="$<$<TARGET_EXISTS:stereohand-lab>:$<TARGET_FILE:stereohand-lab>>")
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120
                       PROPERTIES LABELS ${label})
endfunction()

sh_test(test_kernels unit test_kernels.cpp)
sh_test(test_guided_filter unit test_guided_filter.cpp)
sh_test(test_stereo unit test_stereo.cpp)
sh_test(test_semi_global unit test_semi_global.cpp)
sh_test(test_allocations unit test_allocations.cpp)
sh_test(test_synth unit test_synth.cpp)
sh_test(test_segmentation unit test_segmentation.cpp)
sh_test(test_track unit test_track.cpp)
sh_test(test_middlebury eval test_middlebury.cpp)
sh_test(test_cli eval test_cli.cpp)
add_dependencies(test_cli stereohand)
if(TARGET stereohand-lab)
  add_dependencies(test_cli stereohand-lab)
endif()
if(TARGET sh_stb)
  sh_test(test_stb eval test_stb.cpp)
  target_link_libraries(test_stb PRIVATE sh_synth_files)
  sh_test(test_skin_texture eval test_skin_texture.cpp)
  target_link_libraries(test_skin_texture PRIVATE sh_synth_files)
  sh_test(test_track_stb eval test_track_stb.cpp)
  target_link_libraries(test_track_stb PRIVATE sh_synth_files)
endif()
