# Guest script for tools/vm-run --preset vivid (busybox sh): our V4L2 capture against two
# vivid cameras (/dev/video0, /dev/video1) and a vivid HDMI capture and output pair
# (/dev/video2, /dev/video3), one check of tests/vm_v4l2_probe per line: streaming, the
# side-by-side split, pairing, a known frame looped from the HDMI output back into the
# capture and compared pixel for pixel, a 2560x720 side-by-side stream, the device
# listing, bad requests, then the faults vivid injects (a bad buffer, a failed STREAMON, a
# fatal streaming error, an unplug, last as it removes the node). Environment: PROBE (the
# binary), FRAMES (per streaming check).
: "${PROBE:?}"
frames=${FRAMES:-30}
up() { cut -d' ' -f1 /proc/uptime; }
failures=0
check() { # check ARGS...: one probe command, its output and time kept
  t0=$(up)
  "$PROBE" "$@" >/tmp/check.out 2>&1
  rc=$?
  t1=$(up)
  sed "s|^|  |" /tmp/check.out
  echo "$t0 $t1" | awk -v what="$*" -v rc="$rc" '{printf "check %s: status %d, %.2f s\n", what, rc, $2 - $1}'
  [ "$rc" -eq 0 ] || failures=$((failures + 1))
}
{
  check stream /dev/video0 "$frames"
  check side-by-side /dev/video0 "$frames"
  check paired /dev/video0 /dev/video1 "$frames"
  check loopback /dev/video2 /dev/video3 5
  check wide /dev/video2 "$frames"
  check cameras /dev/video0
  check bad-requests /dev/video0
  check buffer-error /dev/video0
  check streamon-error /dev/video0
  check fatal-error /dev/video0
  check disconnect /dev/video1
  echo "vivid: $failures check(s) failed"
} 2>&1 | tee "$VM_RESULT"
grep -q '^vivid: 0 check' "$VM_RESULT"
