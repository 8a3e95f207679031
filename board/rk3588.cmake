# Rockchip RK3588: 4x Cortex-A76 + 4x Cortex-A55, 512 KiB L2 per big core, 3 MiB L3.
set(STEREOHAND_CPU_FLAGS "-mcpu=cortex-a76")
set(STEREOHAND_CACHE_BUDGET 393216)
# The big cores: the stereo's bands are equal, so a little core would hold up the rest.
set(STEREOHAND_THREADS 4)
# The Cortex-A76 cores are CPUs 4-7 (0-3 are the A55s).
set(STEREOHAND_WORKER_CPUS 4 5 6 7)
# The 4 GiB boards (the smallest common variant): half of it.
set(STEREOHAND_MEMORY_LIMIT_MIB 2048)
# The SoC's own video nodes (ISP, codecs) may take /dev/video0: `stereohand cameras` says
# which node is the camera.
include(${CMAKE_CURRENT_LIST_DIR}/cameras/uvc-side-by-side.cmake)
# RK3588 boards name their header UARTs differently (device-tree overlays): UDP to a
# reader on the board itself until one is set.
set(STEREOHAND_LINK_TRANSPORT udp)
set(STEREOHAND_LINK_HOST 127.0.0.1)
