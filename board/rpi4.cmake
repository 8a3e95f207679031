# Raspberry Pi 4: 4x Cortex-A72, 1 MiB shared L2.
set(STEREOHAND_CPU_FLAGS "-mcpu=cortex-a72")
set(STEREOHAND_CACHE_BUDGET 262144)
set(STEREOHAND_THREADS 4)
set(STEREOHAND_WORKER_CPUS "")
# The 2 GiB Pi 4 (the smallest common variant): half of it.
set(STEREOHAND_MEMORY_LIMIT_MIB 1024)
include(${CMAKE_CURRENT_LIST_DIR}/cameras/uvc-side-by-side.cmake)
# The PL011 UART on GPIO 14/15 (dtoverlay=disable-bt moves Bluetooth off it).
set(STEREOHAND_LINK_TRANSPORT serial)
set(STEREOHAND_LINK_DEVICE /dev/ttyAMA0)
