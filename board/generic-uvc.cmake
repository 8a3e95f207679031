# Any AArch64 Linux board with a side-by-side UVC camera: the toolchain's baseline CPU, a
# conservative share of L2, and UDP to a reader on the board itself (no serial port is on
# every board).
set(STEREOHAND_CPU_FLAGS "")
set(STEREOHAND_CACHE_BUDGET 262144)
set(STEREOHAND_THREADS 4)
set(STEREOHAND_WORKER_CPUS "")
# A 2 GiB board, the smallest common among AArch64 boards with USB 3: half of it.
set(STEREOHAND_MEMORY_LIMIT_MIB 1024)
include(${CMAKE_CURRENT_LIST_DIR}/cameras/uvc-side-by-side.cmake)
set(STEREOHAND_LINK_TRANSPORT udp)
set(STEREOHAND_LINK_HOST 127.0.0.1)
