# GoogleTest from Debian's source package, built for whatever the target is.
set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL SYSTEM)
# Third-party code: not held to our warning flags, and neither optimised nor instrumented
# (at -O3 gtest-all.cc takes 9 s of CPU, under the sanitizers 16 s; at -O1 without them 5).
target_compile_options(gtest PRIVATE -w -O1 -fno-sanitize=all)
target_compile_options(gtest_main PRIVATE -w -O1 -fno-sanitize=all)
include(GoogleTest)

# Threads under qemu-user: with the cross sysroot as qemu's prefix (the toolchains'
# `-L /usr/<triple>`) Debian 12's qemu 7.2 hangs (aarch64) or crashes (armhf) in
# pthread_create; with the multiarch runtime as the prefix it works. That runtime is
# libc6:arm64 / libc6:armhf, which tools/setup-debian.sh's libpng-dev:<arch> brings;
# libstdc++6:<arch> is not installed, so the tests link libstdc++ and libgcc statically.
if(CMAKE_CROSSCOMPILING AND CMAKE_CROSSCOMPILING_EMULATOR)
  list(GET CMAKE_CROSSCOMPILING_EMULATOR 0 qemu)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${qemu} -L /)
  set(sh_test_link_options -static-libstdc++ -static-libgcc)
endif()

# A test's label says where it runs (the test presets in CMakePresets.json select by it):
#   unit      kernels and stages on small generated data: host, host-asan, aarch64, armhf
#   accuracy  whole frames, sequences, real data in ../shared/data: host only
#   cli       the binaries' commands on small inputs: host only (under ASan both binaries'
#             CLI11 units would build again: CI's costliest compiles)
#   vm, api   real drivers in a VM (vm.cmake); other libraries' headers (below): host only
# tests-<label> builds every executable that holds tests of that label. In a parallel
# ctest run the costlier labels start first (ctest has no timings yet in a clean build).
foreach(label unit accuracy cli)
  add_custom_target(tests-${label})
endforeach()
set(cost_unit 1)
set(cost_cli 10)
set(cost_accuracy 100)

# The headers every test parses (GoogleTest, Eigen), compiled once for all of them.
add_library(sh_test_pch OBJECT test_pch.cpp)
target_link_libraries(sh_test_pch PRIVATE sh_pipeline sh_synth sh_eval GTest::gtest)
target_precompile_headers(sh_test_pch PRIVATE test_pch.hpp)

# Every test links these; what a test needs beyond them is added after its sh_test line.
function(sh_test_executable name)
  add_executable(${name} ${ARGN})
  if(TARGET sh_test_pch)
    target_precompile_headers(${name} REUSE_FROM sh_test_pch)
  endif()
  target_link_libraries(${name} PRIVATE sh_pipeline sh_synth sh_eval GTest::gtest_main)
  target_link_options(${name} PRIVATE ${sh_test_link_options})
  target_compile_definitions(${name} PRIVATE STEREOHAND_DATA_DIR="${STEREOHAND_DATA_DIR}")
endfunction()

# The tests of executable `name` that pass the optional TEST_FILTER, labelled `label`.
function(sh_test_label name label)
  gtest_discover_tests(${name} DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 120 ${ARGN}
                       PROPERTIES LABELS ${label} COST ${cost_${label}})
  add_dependencies(tests-${label} ${name})
endfunction()

function(sh_test name label)
  sh_test_executable(${name} ${ARGN})
  sh_test_label(${name} ${label})
endfunction()

# unit
sh_test(test_kernels unit test_kernels.cpp)
sh_test(test_guided_filter unit test_guided_filter.cpp)
sh_test(test_semi_global unit test_semi_global.cpp)
sh_test(test_stereo unit test_stereo.cpp)
sh_test(test_constrained_stereo unit test_constrained_stereo.cpp)
sh_test(test_skin unit test_skin.cpp)
sh_test(test_segment unit test_segment.cpp)
sh_test(test_eval unit test_eval.cpp)
sh_test(test_synth unit test_synth.cpp)
sh_test(test_track unit test_track.cpp)
sh_test(test_pipeline unit test_pipeline.cpp)
sh_test(test_allocations unit test_allocations.cpp)
target_link_libraries(test_allocations PRIVATE sh_link sh_rectify sh_capture sh_emulated ${TURBOJPEG_LIBRARY})
sh_test(test_memory unit test_memory.cpp)
sh_test(test_thread_pool unit test_thread_pool.cpp)
target_link_libraries(test_memory PRIVATE sh_link sh_capture sh_emulated ${TURBOJPEG_LIBRARY})
sh_test(test_rectify unit test_rectify.cpp)
target_link_libraries(test_rectify PRIVATE sh_rectify)
sh_test(test_capture unit test_capture.cpp)
target_link_libraries(test_capture PRIVATE sh_capture ${TURBOJPEG_LIBRARY})
sh_test(test_emulated_camera unit test_emulated_camera.cpp)
target_link_libraries(test_emulated_camera PRIVATE sh_emulated)
sh_test(test_link unit test_link.cpp)
target_link_libraries(test_link PRIVATE sh_link sh_capture)
sh_test(test_service unit test_service.cpp)
target_link_libraries(test_service PRIVATE sh_link sh_capture sh_service ${TURBOJPEG_LIBRARY})
# The configuration, and every board's file as the build makes it.
sh_test(test_config unit test_config.cpp)
target_link_libraries(test_config PRIVATE sh_config)
sh_every_board_toml(${CMAKE_CURRENT_BINARY_DIR}/boards)
target_compile_definitions(test_config PRIVATE STEREOHAND_BOARD_TOMLS="${CMAKE_CURRENT_BINARY_DIR}/boards")
# The test vectors are compared as JSON (nlohmann-json, host builds).
find_package(nlohmann_json 3 QUIET)
if(nlohmann_json_FOUND AND NOT CMAKE_CROSSCOMPILING)
  sh_test(test_link_vectors unit test_link_vectors.cpp)
  target_link_libraries(test_link_vectors PRIVATE sh_link nlohmann_json::nlohmann_json)
  target_compile_definitions(test_link_vectors PRIVATE STEREOHAND_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endif()

# accuracy
sh_test(test_stereo_accuracy accuracy test_stereo_accuracy.cpp)
sh_test(test_constrained_stereo_accuracy accuracy test_constrained_stereo_accuracy.cpp)
sh_test(test_track_accuracy accuracy test_track_accuracy.cpp)

# Chessboard calibration and our rectification of OpenCV's samples (host, with OpenCV).
if(TARGET sh_lab_chessboard)
  sh_test(test_rectify_accuracy accuracy test_rectify_accuracy.cpp)
  target_link_libraries(test_rectify_accuracy PRIVATE sh_lab_chessboard)
endif()

# STB's layout needs libmatio (host builds).
if(TARGET sh_stb)
  sh_test(test_stb unit test_stb.cpp)
  target_link_libraries(test_stb PRIVATE sh_synth_files)
  sh_test(test_stb_accuracy accuracy test_stb_accuracy.cpp)
  target_link_libraries(test_stb_accuracy PRIVATE sh_synth_files)
  sh_test(test_skin_texture accuracy test_skin_texture.cpp)
  target_link_libraries(test_skin_texture PRIVATE sh_synth_files)
  sh_test(test_track_stb accuracy test_track_stb.cpp)
  target_link_libraries(test_track_stb PRIVATE sh_synth_files)
endif()

# cli: the binaries' commands. Those that run whole synthetic sequences and hold their
# figures to a bar are accuracy tests.
set(cli_accuracy
  Cli.EvalSegOnAShortSyntheticSequence
  Cli.EvalTrackOnAShortSyntheticSequence
  Cli.RunKeepsTheMainJobsHand)
list(JOIN cli_accuracy ":" cli_accuracy)
sh_test_executable(test_cli test_cli.cpp test_cli_config.cpp)
target_compile_definitions(test_cli PRIVATE STEREOHAND_BINARY="$<TARGET_FILE:stereohand>"
  STEREOHAND_LAB_BINARY="$<$<TARGET_EXISTS:stereohand-lab>:$<TARGET_FILE:stereohand-lab>>")
add_dependencies(test_cli stereohand)
if(TARGET stereohand-lab)
  add_dependencies(test_cli stereohand-lab)
endif()
sh_test_label(test_cli cli TEST_FILTER "-${cli_accuracy}")
sh_test_label(test_cli accuracy TEST_FILTER "${cli_accuracy}")
include(link_python.cmake)
include(vm.cmake)

# The Debian package's files and control fields, made by cpack from the built binary
# (host; labelled cli, as test_cli it needs the binary built).
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME Package.FilesAndControlFields
    COMMAND ${CMAKE_COMMAND} -DCPACK=${CMAKE_CPACK_COMMAND} -DBINARY_DIR=${CMAKE_BINARY_DIR}
            -DVERSION=${CPACK_PACKAGE_VERSION} -DARCH=${CPACK_DEBIAN_PACKAGE_ARCHITECTURE}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/package_check.cmake)
  set_tests_properties(Package.FilesAndControlFields PROPERTIES LABELS cli COST ${cost_cli} TIMEOUT 300)
endif()

# api: the libcamera source compiled against newer libcamera headers than the build's
# (Debian 13's and unstable's; downloaded once into BUILD/libcamera-api, skipped without
# the network). Host builds.
if(NOT CMAKE_CROSSCOMPILING AND STEREOHAND_LIBCAMERA)
  add_test(NAME Api.LibcameraNewerHeaders
    COMMAND ${CMAKE_SOURCE_DIR}/tools/libcamera-api-check ${CMAKE_BINARY_DIR}/libcamera-api ${CMAKE_CXX_COMPILER})
  set_tests_properties(Api.LibcameraNewerHeaders PROPERTIES LABELS api SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()
