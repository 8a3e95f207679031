# Rockchip RK3588: 4x Cortex-A76 + 4x Cortex-A55, 512 KiB L2 per big core, 3 MiB L3.
set(STEREOHAND_CPU_FLAGS "-mcpu=cortex-a76")
set(STEREOHAND_CACHE_BUDGET 393216)
