# Raspberry Pi 5: 4x Cortex-A76, 512 KiB L2 per core, 2 MiB shared L3.
set(STEREOHAND_CPU_FLAGS "-mcpu=cortex-a76")
set(STEREOHAND_CACHE_BUDGET 393216)
