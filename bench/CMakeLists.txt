# Frame loop for instruction counts under qemu-insn: builds for every target.
add_executable(stereo_frames stereo_frames.cpp)
target_link_libraries(stereo_frames PRIVATE sh_stereo sh_skin sh_segment sh_eval)
# Tracking steps and whole pipeline frames, the same way.
add_executable(track_frames track_frames.cpp)
target_link_libraries(track_frames PRIVATE sh_pipeline sh_synth)
# The background model's kernel twins, the same way.
add_executable(background_frames background_frames.cpp)
target_link_libraries(background_frames PRIVATE sh_skin sh_synth)
# Rectification of raw pairs, the same way.
add_executable(rectify_frames rectify_frames.cpp)
target_link_libraries(rectify_frames PRIVATE sh_rectify)
# YUYV and MJPEG frames to RGB, the same way; the MJPEG frame is encoded at start-up.
add_executable(capture_frames capture_frames.cpp)
target_include_directories(capture_frames SYSTEM PRIVATE ${TURBOJPEG_INCLUDE_DIR})
target_link_libraries(capture_frames PRIVATE sh_capture sh_synth ${TURBOJPEG_LIBRARY})
# The pose link's frame-loop side, the same way. Its writer is a thread: under qemu-user
# that needs the multiarch runtime as the prefix (`-L /`, tests/CMakeLists.txt), which has
# no libstdc++ of the target.
add_executable(link_frames link_frames.cpp)
target_link_libraries(link_frames PRIVATE sh_link)
if(CMAKE_CROSSCOMPILING)
  target_link_options(link_frames PRIVATE -static-libstdc++ -static-libgcc)
endif()

# Google Benchmark (host), with OpenCV's StereoBM / StereoSGBM as peers where installed.
if(STEREOHAND_BENCHMARKS AND NOT CMAKE_CROSSCOMPILING)
  find_package(benchmark REQUIRED)
  find_package(OpenCV QUIET COMPONENTS core calib3d video)
  add_executable(bench_stereo bench_stereo.cpp)
  target_link_libraries(bench_stereo PRIVATE sh_stereo sh_eval benchmark::benchmark)
  target_compile_definitions(bench_stereo PRIVATE STEREOHAND_DATA_DIR="${STEREOHAND_DATA_DIR}")
  add_executable(bench_segment bench_segment.cpp)
  target_link_libraries(bench_segment PRIVATE sh_synth sh_pipeline benchmark::benchmark)
  add_executable(bench_synth bench_synth.cpp)
  target_link_libraries(bench_synth PRIVATE sh_synth benchmark::benchmark)
  add_executable(bench_track bench_track.cpp)
  target_link_libraries(bench_track PRIVATE sh_track sh_synth benchmark::benchmark)
  add_executable(bench_link bench_link.cpp)
  target_link_libraries(bench_link PRIVATE sh_link benchmark::benchmark)
  add_executable(bench_rectify bench_rectify.cpp)
  target_link_libraries(bench_rectify PRIVATE sh_rectify benchmark::benchmark)
  add_executable(bench_capture bench_capture.cpp)
  target_include_directories(bench_capture SYSTEM PRIVATE ${TURBOJPEG_INCLUDE_DIR})
  target_link_libraries(bench_capture PRIVATE sh_capture sh_synth ${TURBOJPEG_LIBRARY} benchmark::benchmark)
  if(OpenCV_FOUND)
    target_link_libraries(bench_stereo PRIVATE ${OpenCV_LIBS})
    if(TARGET sh_stb)
      add_executable(compare_background compare_background.cpp)
      target_link_libraries(compare_background PRIVATE sh_stb sh_skin sh_eval ${OpenCV_LIBS})
    endif()
    target_compile_definitions(bench_stereo PRIVATE STEREOHAND_OPENCV_PEER=1)
  endif()
endif()
