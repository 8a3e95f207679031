# Rockchip RK3588: 4x Cortex-A76 + 4x Cortex-A55, 512 KiB L2 per big core, 3 MiB L3.
set(STEREOHAND_CPU_FLAGS "-mcpu=cortex-a76")
set(STEREOHAND_CACHE_BUDGET 393216)
# The big cores: the stereo's bands are equal, so a little core would hold up the rest.
set(STEREOHAND_THREADS 4)
# A side-by-side UVC camera. The SoC's own video nodes (ISP, codecs) may take the low
# numbers: `stereohand cameras` lists which is the camera.
set(STEREOHAND_INPUT v4l2)
set(STEREOHAND_CAMERA_DEVICES /dev/video0)
set(STEREOHAND_CAMERA_WIDTH 2560)
set(STEREOHAND_CAMERA_HEIGHT 720)
set(STEREOHAND_CAMERA_FPS 30)
set(STEREOHAND_CAMERA_FORMAT mjpeg)
set(STEREOHAND_CALIBRATION /etc/stereohand/calibration.yml)
# RK3588 boards name their header UARTs differently (device-tree overlays): UDP to a
# reader on the board itself until one is set.
set(STEREOHAND_LINK_TRANSPORT udp)
set(STEREOHAND_LINK_HOST 127.0.0.1)
set(STEREOHAND_LINK_PORT 5005)
