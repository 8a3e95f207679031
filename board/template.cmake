# Board description template: copy to board/<name>.cmake and fill in. The build settings
# come first; the rest are the board's defaults of the configuration's keys (in brackets,
# docs/CONFIG.md), installed as /etc/stereohand/stereohand.toml.
# CPU tuning passed to the compiler (leave empty for the toolchain's baseline).
set(STEREOHAND_CPU_FLAGS "")
# Bytes of L2 cache one aggregation worker may use (per core share).
set(STEREOHAND_CACHE_BUDGET 262144)
# The stereo's worker threads, one per fast core (stereo.threads).
set(STEREOHAND_THREADS 4)
# The CPU of each stereo worker, worker i on the i-th (modulo the list), worker 0 being the
# frame loop's own thread; empty: where the scheduler puts them (system.worker_cpus). A
# big.LITTLE board lists its big cores.
set(STEREOHAND_WORKER_CPUS "")
# Start-up memory allowed, MiB (system.memory_limit_mib; 0: no limit): about half the
# smallest common RAM variant, the rest left to the OS and the camera driver.
set(STEREOHAND_MEMORY_LIMIT_MIB 1024)
# The input: v4l2 or libcamera cameras, or synth, the synthetic scene (input.source).
set(STEREOHAND_INPUT v4l2)
# One side-by-side camera, or two as "LEFT;RIGHT" (here two UVC cameras): V4L2 device
# paths, libcamera indices or ids; empty for synth (camera.devices). For the common
# side-by-side UVC camera, include(${CMAKE_CURRENT_LIST_DIR}/cameras/uvc-side-by-side.cmake)
# sets these camera settings and the calibration.
set(STEREOHAND_CAMERA_DEVICES /dev/video0 /dev/video2)
# A camera's frame: pixels and frames per second; 0 x 0 for the input's usual size
# (camera.width, camera.height, camera.fps).
set(STEREOHAND_CAMERA_WIDTH 1280)
set(STEREOHAND_CAMERA_HEIGHT 720)
set(STEREOHAND_CAMERA_FPS 30)
# What the camera sends: yuyv or mjpeg (camera.format).
set(STEREOHAND_CAMERA_FORMAT yuyv)
# The stereo calibration file, "" for none (camera.calibration).
set(STEREOHAND_CALIBRATION /etc/stereohand/calibration.yml)
# Where the poses go: none, serial, udp, file or stdout (link.transport), and the serial
# port (link.device, link.baud, link.rtscts) or the UDP peer (link.host, link.port). The
# ones a board leaves out: no device, 115200 baud, no RTS/CTS, no host, port 5005.
set(STEREOHAND_LINK_TRANSPORT serial)
set(STEREOHAND_LINK_DEVICE /dev/ttyS0)
set(STEREOHAND_LINK_BAUD 115200)
set(STEREOHAND_LINK_RTSCTS false)
# A PNG of the model over the last frame, "" (the default) for none (output.overlay).
set(STEREOHAND_OVERLAY "")
# Frames to run, 0 (the default) until stopped (input.frames).
set(STEREOHAND_FRAMES 0)
