cmake_minimum_required(VERSION 3.25)
project(stereohand VERSION 0.1 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(STEREOHAND_TESTS "Build the tests" ON)
option(STEREOHAND_BENCHMARKS "Build the benchmarks (host)" OFF)
option(STEREOHAND_NATIVE "Tune for the build machine (host builds)" OFF)
option(STEREOHAND_SANITIZE "AddressSanitizer and UBSan" OFF)
option(STEREOHAND_FUZZ "The libFuzzer targets of tests/fuzz (clang)" OFF)
set(STEREOHAND_BOARD "host-emulated" CACHE STRING "Board description from board/ (e.g. rpi4)")
set(STEREOHAND_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Test data")

set(STEREOHAND_CPU_FLAGS "")
# Cache one aggregation worker may fill: a board file sets its own; x86 hosts have a
# large L3, other targets get a conservative share of L2.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set(STEREOHAND_CACHE_BUDGET 4194304)
else()
  set(STEREOHAND_CACHE_BUDGET 524288)
endif()
include(src/config/config.cmake)
sh_include_board(${STEREOHAND_BOARD})
separate_arguments(cpu_flags UNIX_COMMAND "${STEREOHAND_CPU_FLAGS}")
add_compile_options(${cpu_flags})

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow
                    -ffp-contract=off)
if(STEREOHAND_NATIVE AND NOT CMAKE_CROSSCOMPILING)
  add_compile_options(-march=native)
endif()
if(STEREOHAND_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(STEREOHAND_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(PNG REQUIRED)

# Kernels: NEON intrinsics, through SIMDe where the target is not ARM.
add_library(sh_simd STATIC
  simd/background_gmm.cpp simd/colour.cpp simd/census.cpp simd/hamming_cost.cpp simd/guided_kernels.cpp simd/wta.cpp simd/semi_global.cpp
  simd/constrained_pull.cpp simd/remap.cpp)
target_include_directories(sh_simd PUBLIC ${CMAKE_SOURCE_DIR})
if(NOT CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm)")
  find_path(SIMDE_INCLUDE_DIR simde/arm/neon.h REQUIRED)
  target_include_directories(sh_simd SYSTEM PUBLIC ${SIMDE_INCLUDE_DIR})
endif()

# One library per src/ folder, in the pipeline's order. The stages work on buffers sized
# at start-up and do no I/O; image/ reads and writes PNG files.
find_package(ZLIB REQUIRED)  # CRC-32 of profile files
find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_library(sh_core STATIC src/core/thread_pool.cpp src/core/memory_ledger.cpp)
target_include_directories(sh_core PUBLIC ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR})
target_link_libraries(sh_core PUBLIC Threads::Threads)

add_library(sh_image STATIC src/image/png_io.cpp)
target_link_libraries(sh_image PUBLIC sh_core sh_simd PRIVATE PNG::PNG)

# Frame sources and the stereo rig; STB replay (sh_stb, below) needs libmatio.
add_library(sh_input STATIC src/input/rig.cpp)
target_link_libraries(sh_input PUBLIC sh_image)

# Calibration files (yaml-cpp) and rectification: tables at start-up, a remap per frame.
# Debian's libyaml-cpp-dev is not co-installable across architectures: the cross builds
# take the headers from it (they are the same on every one) and link the target's
# runtime library, libyaml-cpp0.7:<arch>.
find_path(YAML_CPP_INCLUDE_DIR yaml-cpp/yaml.h REQUIRED)
find_library(YAML_CPP_LIBRARY NAMES yaml-cpp libyaml-cpp.so.0.7 REQUIRED)
add_library(sh_rectify STATIC src/rectify/calibration.cpp src/rectify/rectification.cpp src/rectify/rectifier.cpp)
target_include_directories(sh_rectify SYSTEM PRIVATE ${YAML_CPP_INCLUDE_DIR})
target_link_libraries(sh_rectify PUBLIC sh_input sh_simd PRIVATE ${YAML_CPP_LIBRARY} Eigen3::Eigen)

add_library(sh_stereo STATIC
  src/stereo/census_cost.cpp src/stereo/guide.cpp src/stereo/guided_aggregation.cpp src/stereo/stereo.cpp
  src/stereo/constrained_stereo.cpp src/stereo/disparity_window.cpp src/stereo/semi_global.cpp
  src/stereo/hand_stereo.cpp)
target_link_libraries(sh_stereo PUBLIC sh_input sh_simd)
target_compile_definitions(sh_stereo PUBLIC STEREOHAND_CACHE_BUDGET=${STEREOHAND_CACHE_BUDGET})

add_library(sh_skin STATIC src/skin/background_gmm.cpp src/skin/skin_model.cpp src/skin/skin_training.cpp)
target_link_libraries(sh_skin PUBLIC sh_input sh_simd)

add_library(sh_segment STATIC src/segment/hand_segmenter.cpp src/segment/region_holes.cpp)
target_link_libraries(sh_segment PUBLIC sh_image)

# Hand tracking: a sphere model fitted by PSO / ICPPSO. Its own hand geometry: it does
# not link the generator's.
add_library(sh_track STATIC
  src/track/hand_model.cpp src/track/observation.cpp src/track/cost.cpp src/track/shape_calibration.cpp
  src/track/tracker.cpp)
target_link_libraries(sh_track PUBLIC sh_segment Eigen3::Eigen)
# sqrt without errno lets the cost's point-to-sphere loop vectorise.
target_compile_options(sh_track PRIVATE -fno-math-errno)

# The whole per-frame path after capture, and the frame loop with its sinks.
add_library(sh_pipeline STATIC
  src/pipeline/hand_pipeline.cpp src/pipeline/runner.cpp src/pipeline/status_line.cpp src/pipeline/overlay.cpp
  src/pipeline/user_profile.cpp)
target_link_libraries(sh_pipeline PUBLIC sh_stereo sh_skin sh_segment sh_track PRIVATE ZLIB::ZLIB)

# Synthetic stereo hand scenes with ground truth: the emulated input.
add_library(sh_synth STATIC
  src/synth/hand.cpp src/synth/motion.cpp src/synth/scene.cpp src/synth/render.cpp src/synth/synth_source.cpp)
target_link_libraries(sh_synth PUBLIC sh_input Eigen3::Eigen)

# Scoring against ground truth, generated test scenes, colour maps.
add_library(sh_eval STATIC
  src/eval/middlebury.cpp src/eval/scene.cpp src/eval/colormap.cpp src/eval/hand_error.cpp src/eval/texture.cpp)
target_link_libraries(sh_eval PUBLIC sh_image)

# STB-layout files need libmatio (host builds; the cross builds leave it out).
find_library(MATIO_LIBRARY matio)
find_path(MATIO_INCLUDE_DIR matio.h)
if(MATIO_LIBRARY AND MATIO_INCLUDE_DIR)
  add_library(sh_stb STATIC src/input/stb.cpp)
  target_include_directories(sh_stb SYSTEM PRIVATE ${MATIO_INCLUDE_DIR})
  target_link_libraries(sh_stb PUBLIC sh_input PRIVATE ${MATIO_LIBRARY})
  add_library(sh_synth_files STATIC src/synth/write_sequence.cpp)
  target_link_libraries(sh_synth_files PUBLIC sh_synth sh_stb)
endif()

# OS and device code behind small interfaces: serial ports, UDP, files, thermal zones, signals.
add_library(sh_platform STATIC platform/byte_link.cpp platform/serial_port.cpp platform/serial_baud_linux.cpp
  platform/realtime.cpp
  platform/thermal.cpp platform/stop_signals.cpp)
target_link_libraries(sh_platform PUBLIC sh_core)
# systemd's readiness, watchdog and status messages (libsystemd-dev, every preset).
find_library(SYSTEMD_LIBRARY systemd REQUIRED)
find_path(SYSTEMD_INCLUDE_DIR systemd/sd-daemon.h REQUIRED)
add_library(sh_service STATIC platform/service_notify.cpp)
target_include_directories(sh_service SYSTEM PRIVATE ${SYSTEMD_INCLUDE_DIR})
target_link_libraries(sh_service PUBLIC sh_core PRIVATE ${SYSTEMD_LIBRARY})
# Cameras: V4L2 capture and the stereo sources over it (side-by-side, paired); MJPEG
# through libjpeg-turbo (libturbojpeg0-dev, every preset).
find_library(TURBOJPEG_LIBRARY turbojpeg REQUIRED)
find_path(TURBOJPEG_INCLUDE_DIR turbojpeg.h REQUIRED)
add_library(sh_capture STATIC platform/v4l2_device.cpp platform/stereo_capture.cpp platform/mjpeg_decoder.cpp)
target_include_directories(sh_capture SYSTEM PRIVATE ${TURBOJPEG_INCLUDE_DIR})
target_link_libraries(sh_capture PUBLIC sh_input sh_simd PRIVATE ${TURBOJPEG_LIBRARY})
# libcamera (libcamera-dev, every preset; Debian 12 has 0.0.3): CSI sensors on the boards.
# Its headers are architecture-independent, its libraries per architecture.
option(STEREOHAND_LIBCAMERA "The libcamera source (--input libcamera:...)" ON)
if(STEREOHAND_LIBCAMERA)
  find_path(LIBCAMERA_INCLUDE_DIR libcamera/camera_manager.h PATH_SUFFIXES libcamera REQUIRED)
  find_library(LIBCAMERA_LIBRARY camera REQUIRED)
  find_library(LIBCAMERA_BASE_LIBRARY camera-base REQUIRED)
  target_sources(sh_capture PRIVATE platform/libcamera_device.cpp)
  target_include_directories(sh_capture SYSTEM PRIVATE ${LIBCAMERA_INCLUDE_DIR})
  target_link_libraries(sh_capture PRIVATE ${LIBCAMERA_LIBRARY} ${LIBCAMERA_BASE_LIBRARY})
else()
  target_sources(sh_capture PRIVATE platform/libcamera_absent.cpp)
endif()

# Emulated cameras (--input emulated:...): a synthetic scene served through the capture sources.
add_library(sh_emulated STATIC platform/emulated_camera.cpp platform/emulated_source.cpp)
target_link_libraries(sh_emulated PUBLIC sh_capture sh_synth)

# The pose link (docs/protocol.md): encoding, the writer thread, the frame loop's sink,
# and the decoder the host tools and tests share.
find_package(Git QUIET)
set(firmware_version "${PROJECT_VERSION}")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --tags WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                  OUTPUT_VARIABLE git_version OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE git_failed)
  if(NOT git_failed AND git_version)
    set(firmware_version "${git_version}")
  endif()
endif()
add_library(sh_link_protocol STATIC src/link/protocol.cpp src/link/decoder.cpp src/link/json.cpp)
target_link_libraries(sh_link_protocol PUBLIC sh_core PRIVATE ZLIB::ZLIB)
add_library(sh_link STATIC src/link/link_writer.cpp src/link/link_latency.cpp src/link/link_tools.cpp
  src/link/pose_link.cpp)
target_link_libraries(sh_link PUBLIC sh_link_protocol sh_pipeline sh_platform)
set_source_files_properties(src/link/pose_link.cpp PROPERTIES COMPILE_DEFINITIONS
  "STEREOHAND_FIRMWARE_VERSION=\"${firmware_version}\";STEREOHAND_BOARD_NAME=\"${STEREOHAND_BOARD}\"")

# The configuration: src/config/config.cmake.
sh_config_library()

# The options both binaries share.
add_library(sh_cli STATIC src/app/options.cpp)
target_link_libraries(sh_cli PUBLIC sh_stereo sh_eval sh_synth)

# The product: the main job and the stereo core; builds for every preset.
add_executable(stereohand
  src/app/main.cpp src/app/run_command.cpp src/app/main_job.cpp src/app/stereo_commands.cpp
  src/app/link_commands.cpp src/app/camera_commands.cpp src/app/service_report.cpp)
target_link_libraries(stereohand PRIVATE sh_cli sh_pipeline sh_link sh_synth sh_eval sh_rectify sh_capture sh_service
  sh_emulated)
if(TARGET sh_stb)
  target_link_libraries(stereohand PRIVATE sh_stb)
  target_compile_definitions(stereohand PRIVATE STEREOHAND_HAVE_STB=1)
endif()
# run's configuration: src/config/config.cmake.
target_sources(stereohand PRIVATE src/app/run_config.cpp)
target_link_libraries(stereohand PRIVATE sh_config)
install(TARGETS stereohand)
include(packaging/package.cmake)

# The research tools: synthetic sequences, evaluations, figures (host, with libmatio).
if(TARGET sh_stb)
  add_executable(stereohand-lab
    tools/lab/main.cpp tools/lab/stereo_commands.cpp tools/lab/synth_commands.cpp tools/lab/seg_commands.cpp
    tools/lab/track_commands.cpp tools/lab/track_plot.cpp)
  target_include_directories(stereohand-lab PRIVATE ${CMAKE_SOURCE_DIR}/tools)
  target_link_libraries(stereohand-lab PRIVATE sh_cli sh_pipeline sh_synth_files sh_eval)
endif()
# Chessboard calibration with OpenCV (host): `stereohand-lab calibrate` and its test.
if(NOT CMAKE_CROSSCOMPILING)
  find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs calib3d)
endif()
if(OpenCV_FOUND)
  add_library(sh_lab_chessboard STATIC tools/lab/chessboard.cpp)
  target_include_directories(sh_lab_chessboard PUBLIC ${CMAKE_SOURCE_DIR}/tools)
  target_include_directories(sh_lab_chessboard SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(sh_lab_chessboard PUBLIC sh_rectify ${OpenCV_LIBS})
  if(TARGET stereohand-lab)
    target_sources(stereohand-lab PRIVATE tools/lab/calibrate_command.cpp)
    target_link_libraries(stereohand-lab PRIVATE sh_lab_chessboard)
    target_compile_definitions(stereohand-lab PRIVATE STEREOHAND_LAB_CALIBRATE=1)
  endif()
endif()

if(STEREOHAND_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(STEREOHAND_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
add_subdirectory(bench)
