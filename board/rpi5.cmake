# Raspberry Pi 5: 4x Cortex-A76, 512 KiB L2 per core, 2 MiB shared L3.
set(STEREOHAND_CPU_FLAGS "-mcpu=cortex-a76")
set(STEREOHAND_CACHE_BUDGET 393216)
set(STEREOHAND_THREADS 4)
set(STEREOHAND_WORKER_CPUS "")
# The 2 GiB Pi 5 (the smallest common variant): half of it.
set(STEREOHAND_MEMORY_LIMIT_MIB 1024)
# Two CSI sensors (CAM0, CAM1) through libcamera, paired by sensor timestamp.
set(STEREOHAND_INPUT libcamera)
set(STEREOHAND_CAMERA_DEVICES 0 1)
set(STEREOHAND_CAMERA_WIDTH 1280)
set(STEREOHAND_CAMERA_HEIGHT 720)
set(STEREOHAND_CAMERA_FPS 30)
set(STEREOHAND_CAMERA_FORMAT yuyv)
set(STEREOHAND_CALIBRATION /etc/stereohand/calibration.yml)
# The 40-pin header's UART0 (GPIO 14/15, dtparam=uart0=on); the debug connector is ttyAMA10.
set(STEREOHAND_LINK_TRANSPORT serial)
set(STEREOHAND_LINK_DEVICE /dev/ttyAMA0)
