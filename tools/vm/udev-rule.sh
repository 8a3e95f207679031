# Guest script for tools/vm-udev-test (busybox sh): the package's udev rule against the
# real devices of a USB serial link. udevadm test runs the rules on each device as udevd
# would on its "add" event, and prints the properties they leave.
# Environment: UDEVADM (Debian's udevadm), RULE (packaging/70-stereohand.rules).
: "${UDEVADM:?}" "${RULE:?}"
mkdir -p /etc/udev/rules.d /run/udev
cp "$RULE" /etc/udev/rules.d/
usb=$(grep -l '^0525$' /sys/bus/usb/devices/*/idVendor | head -n 1)
usb=${usb%/idVendor}
ignored() { # ignored SYSPATH: 1 when the rules set ID_MM_DEVICE_IGNORE=1 on it, else 0
  "$UDEVADM" test --action=add "$1" >/tmp/test.out 2>&1
  grep -qx 'ID_MM_DEVICE_IGNORE=1' /tmp/test.out && echo 1 || echo 0
}
{
  echo "gadget $(ignored /sys/class/tty/ttyGS0)"
  echo "acm $(ignored /sys/class/tty/ttyACM0)"
  echo "usb_device $( [ -n "$usb" ] && ignored "$usb" || echo none)"
  echo "console $(ignored /sys/class/tty/ttyS0)"
} >"$VM_RESULT"
cat "$VM_RESULT"
tail -n 5 /tmp/test.out
