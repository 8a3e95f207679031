# NVIDIA Jetson Orin Nano: 6x Cortex-A78AE, 256 KiB L2 per core, 2 MiB L3 per cluster.
set(STEREOHAND_CPU_FLAGS "-mcpu=cortex-a78ae")
set(STEREOHAND_CACHE_BUDGET 262144)
set(STEREOHAND_THREADS 6)
set(STEREOHAND_WORKER_CPUS "")
# The 4 GB Orin Nano (the smallest variant; the GPU shares it): half of it.
set(STEREOHAND_MEMORY_LIMIT_MIB 2048)
include(${CMAKE_CURRENT_LIST_DIR}/cameras/uvc-side-by-side.cmake)
# The 40-pin header's UART (pins 8 and 10).
set(STEREOHAND_LINK_TRANSPORT serial)
set(STEREOHAND_LINK_DEVICE /dev/ttyTHS0)
