# Board description template: copy to board/<name>.cmake and fill in.
# CPU tuning passed to the compiler (leave empty for the toolchain's baseline).
set(STEREOHAND_CPU_FLAGS "")
# Bytes of L2 cache one aggregation worker may use (per core share).
set(STEREOHAND_CACHE_BUDGET 262144)
