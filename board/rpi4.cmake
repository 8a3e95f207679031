# Raspberry Pi 4: 4x Cortex-A72, 1 MiB shared L2.
set(STEREOHAND_CPU_FLAGS "-mcpu=cortex-a72")
set(STEREOHAND_CACHE_BUDGET 262144)
