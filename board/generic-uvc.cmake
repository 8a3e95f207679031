# Any AArch64 Linux board with a side-by-side UVC camera: the toolchain's baseline CPU and
# a conservative share of L2.
set(STEREOHAND_CPU_FLAGS "")
set(STEREOHAND_CACHE_BUDGET 262144)
set(STEREOHAND_THREADS 4)
set(STEREOHAND_INPUT v4l2)
set(STEREOHAND_CAMERA_DEVICES /dev/video0)
set(STEREOHAND_CAMERA_WIDTH 2560)
set(STEREOHAND_CAMERA_HEIGHT 720)
set(STEREOHAND_CAMERA_FPS 30)
set(STEREOHAND_CAMERA_FORMAT mjpeg)
set(STEREOHAND_CALIBRATION /etc/stereohand/calibration.yml)
# No serial port every board has: UDP to a reader on the board itself.
set(STEREOHAND_LINK_TRANSPORT udp)
set(STEREOHAND_LINK_HOST 127.0.0.1)
set(STEREOHAND_LINK_PORT 5005)
