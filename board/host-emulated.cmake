# The default when no board is given: any machine, the synthetic scene in, the report on
# standard output and no link (what `stereohand run` does with no options). The CPU flags
# and cache budget stay the toolchain's (CMakeLists.txt).
set(STEREOHAND_THREADS 2)
set(STEREOHAND_WORKER_CPUS "")
# A 2 GiB machine's half: the synthetic run takes about 440 MiB.
set(STEREOHAND_MEMORY_LIMIT_MIB 1024)
set(STEREOHAND_INPUT synth)
set(STEREOHAND_CAMERA_DEVICES "")
set(STEREOHAND_CAMERA_WIDTH 0)
set(STEREOHAND_CAMERA_HEIGHT 0)
set(STEREOHAND_CAMERA_FPS 30)
set(STEREOHAND_CAMERA_FORMAT yuyv)
set(STEREOHAND_CALIBRATION "")
set(STEREOHAND_LINK_TRANSPORT none)
set(STEREOHAND_OVERLAY stereohand-run.png)
set(STEREOHAND_FRAMES 90)
