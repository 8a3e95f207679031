# NVIDIA Jetson Orin: Cortex-A78AE clusters, 256 KiB L2 per core, 2 MiB L3 per cluster.
set(STEREOHAND_CPU_FLAGS "-mcpu=cortex-a78ae")
set(STEREOHAND_CACHE_BUDGET 262144)
