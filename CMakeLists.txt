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
set(STEREOHAND_BOARD "" CACHE STRING "Board description from board/ (e.g. rpi4)")
set(STEREOHAND_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Test data")

set(STEREOHAND_CPU_FLAGS "")
# Cache one aggregation worker may fill: a board file sets its own; x86 hosts have a
# large L3, other targets get a conservative share of L2.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set(STEREOHAND_CACHE_BUDGET 4194304)
else()
  set(STEREOHAND_CACHE_BUDGET 524288)
endif()
if(STEREOHAND_BOARD)
  if(NOT EXISTS "${CMAKE_SOURCE_DIR}/board/${STEREOHAND_BOARD}.cmake")
    message(FATAL_ERROR "no board/${STEREOHAND_BOARD}.cmake")
  endif()
  include("${CMAKE_SOURCE_DIR}/board/${STEREOHAND_BOARD}.cmake")
endif()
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

find_package(Threads REQUIRED)
find_package(PNG REQUIRED)

# Kernels: NEON intrinsics, through SIMDe where the target is not ARM.
add_library(sh_simd STATIC
  simd/background_gmm.cpp simd/colour.cpp simd/census.cpp simd/hamming_cost.cpp simd/guided_kernels.cpp simd/wta.cpp simd/semi_global.cpp
  simd/constrained_pull.cpp)
target_include_directories(sh_simd PUBLIC ${CMAKE_SOURCE_DIR})
if(NOT CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm)")
  find_path(SIMDE_INCLUDE_DIR simde/arm/neon.h REQUIRED)
  target_include_directories(sh_simd SYSTEM PUBLIC ${SIMDE_INCLUDE_DIR})
endif()

# The pipeline: fixed-memory stages over buffers sized at start-up. No I/O here.
add_library(sh_pipeline STATIC
  src/core/thread_pool.cpp
  src/stereo/census_cost.cpp src/stereo/guide.cpp src/stereo/guided_aggregation.cpp
  src/stereo/stereo.cpp src/stereo/constrained_stereo.cpp src/stereo/disparity_window.cpp
  src/stereo/semi_global.cpp
  src/skin/background_gmm.cpp src/skin/skin_model.cpp
  src/segment/hand_segmenter.cpp src/segment/region_holes.cpp)
find_package(ZLIB REQUIRED)  # CRC-32 of model files
target_include_directories(sh_pipeline PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(sh_pipeline PUBLIC sh_simd Threads::Threads PRIVATE ZLIB::ZLIB)
target_compile_definitions(sh_pipeline PUBLIC STEREOHAND_CACHE_BUDGET=${STEREOHAND_CACHE_BUDGET})

# Synthetic stereo hand scenes with ground truth (emulated input; no I/O here).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
add_library(sh_synth STATIC
  src/input/rig.cpp
  src/synth/hand.cpp src/synth/motion.cpp src/synth/scene.cpp src/synth/render.cpp
  src/synth/synth_source.cpp)
target_include_directories(sh_synth PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(sh_synth PUBLIC Eigen3::Eigen)

# Hand tracking: a sphere model fitted by PSO / ICPPSO. Its own hand geometry: it does
# not link the generator's.
add_library(sh_track STATIC
  src/track/hand_model.cpp src/track/observation.cpp src/track/cost.cpp src/track/tracker.cpp)
target_include_directories(sh_track PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(sh_track PUBLIC sh_pipeline Eigen3::Eigen)
# sqrt without errno lets the cost's point-to-sphere loop vectorise.
target_compile_options(sh_track PRIVATE -fno-math-errno)

# The whole per-frame path after capture: skin, stereo, hand mask, tracking.
add_library(sh_hand STATIC src/pipeline/hand_pipeline.cpp)
target_link_libraries(sh_hand PUBLIC sh_track)

# Files and evaluation.
add_library(sh_io STATIC src/image/png_io.cpp src/eval/middlebury.cpp src/eval/scene.cpp
                         src/eval/colormap.cpp src/eval/hand_error.cpp src/eval/texture.cpp)
target_link_libraries(sh_io PUBLIC sh_pipeline PNG::PNG)

# STB replay needs libmatio (host builds; the cross builds leave it out).
find_library(MATIO_LIBRARY matio)
find_path(MATIO_INCLUDE_DIR matio.h)
if(MATIO_LIBRARY AND MATIO_INCLUDE_DIR)
  add_library(sh_stb STATIC src/input/stb.cpp src/synth/write_sequence.cpp)
  target_include_directories(sh_stb SYSTEM PRIVATE ${MATIO_INCLUDE_DIR})
  target_link_libraries(sh_stb PUBLIC sh_io sh_synth PRIVATE ${MATIO_LIBRARY})
endif()

add_executable(stereohand src/app/main.cpp src/app/commands.cpp src/app/synth_commands.cpp src/app/run_command.cpp)
target_link_libraries(stereohand PRIVATE sh_io sh_synth sh_hand)
if(TARGET sh_stb)
  target_sources(stereohand PRIVATE src/app/seg_commands.cpp src/app/track_commands.cpp)
  target_link_libraries(stereohand PRIVATE sh_stb)
  target_compile_definitions(stereohand PRIVATE STEREOHAND_HAVE_STB=1)
endif()
install(TARGETS stereohand)

if(STEREOHAND_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
add_subdirectory(bench)
