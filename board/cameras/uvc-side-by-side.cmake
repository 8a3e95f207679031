# A side-by-side UVC stereo camera on /dev/video0: both views in one 2560x720 frame, which
# needs MJPEG for 30 fps over USB 2. Included by the boards that have one.
set(STEREOHAND_INPUT v4l2)
set(STEREOHAND_CAMERA_DEVICES /dev/video0)
set(STEREOHAND_CAMERA_WIDTH 2560)
set(STEREOHAND_CAMERA_HEIGHT 720)
set(STEREOHAND_CAMERA_FPS 30)
set(STEREOHAND_CAMERA_FORMAT mjpeg)
set(STEREOHAND_CALIBRATION /etc/stereohand/calibration.yml)
