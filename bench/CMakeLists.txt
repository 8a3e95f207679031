# Frame loop for instruction counts under qemu-insn: builds for every target.
add_executable(stereo_frames stereo_frames.cpp)
target_link_libraries(stereo_frames PRIVATE sh_io)

# Google Benchmark (host), with OpenCV's StereoBM / StereoSGBM as peers where installed.
if(STEREOHAND_BENCHMARKS AND NOT CMAKE_CROSSCOMPILING)
  find_package(benchmark REQUIRED)
  find_package(OpenCV QUIET COMPONENTS core calib3d)
  add_executable(bench_stereo bench_stereo.cpp)
  target_link_libraries(bench_stereo PRIVATE sh_io benchmark::benchmark)
  target_compile_definitions(bench_stereo PRIVATE STEREOHAND_DATA_DIR="${STEREOHAND_DATA_DIR}")
  add_executable(bench_synth bench_synth.cpp)
  target_link_libraries(bench_synth PRIVATE sh_synth benchmark::benchmark)
  if(OpenCV_FOUND)
    target_link_libraries(bench_stereo PRIVATE ${OpenCV_LIBS})
    target_compile_definitions(bench_stereo PRIVATE STEREOHAND_OPENCV_PEER=1)
  endif()
endif()
