# Guest script for tools/vm-link-test (busybox sh): the pose link over a real USB serial
# driver. `stereohand listen` on the host side (/dev/ttyACM0) decodes what `stereohand send`
# writes through the device's link writer on the gadget side (/dev/ttyGS0).
# Environment: STEREOHAND (the binary), POSES (a recorded stream), MESSAGES (how many
# messages listen waits for).
: "${STEREOHAND:?}" "${POSES:?}" "${MESSAGES:?}"
stty -F /dev/ttyGS0 raw -echo
stty -F /dev/ttyACM0 raw -echo
up() { cut -d' ' -f1 /proc/uptime; }
why() { # why STATUS: a word on a program's exit status
  case $1 in
    132) echo " (SIGILL: the binary uses instructions the emulated CPU lacks; a build without STEREOHAND_NATIVE runs)" ;;
    139) echo " (SIGSEGV)" ;;
    134) echo " (SIGABRT)" ;;
  esac
}
"$STEREOHAND" listen /dev/ttyACM0 --messages "$MESSAGES" >/tmp/arrived.jsonl 2>/tmp/listen.err &
listener=$!
# Bounded wait (20 s) until some process holds ttyACM0 open, so no byte is sent before.
i=0
until ls -l /proc/[0-9]*/fd 2>/dev/null | grep -q ttyACM0; do
  i=$((i + 1))
  if [ "$i" -gt 200 ] || ! kill -0 "$listener" 2>/dev/null; then
    wait "$listener"; rc=$?
    echo "pose-link: listen never opened /dev/ttyACM0 (status $rc$(why $rc))"
    cat /tmp/listen.err
    exit 1
  fi
  usleep 100000
done
t0=$(up)
"$STEREOHAND" send "$POSES" --link serial:/dev/ttyGS0 2>/tmp/send.err
send_rc=$?
t1=$(up)
# Bounded wait for listen: 60 s after send is done, 5 s when send failed.
limit=600
[ "$send_rc" -eq 0 ] || limit=50
i=0
while kill -0 "$listener" 2>/dev/null; do
  i=$((i + 1))
  if [ "$i" -gt "$limit" ]; then
    kill "$listener"
    echo "pose-link: listen still waiting $((limit / 10)) s after send; $(wc -l </tmp/arrived.jsonl) of $MESSAGES messages arrived"
    break
  fi
  usleep 100000
done
wait "$listener"
listen_rc=$?
t2=$(up)
cp /tmp/arrived.jsonl "$VM_RESULT"
echo "pose-link: send status $send_rc$(why $send_rc), listen status $listen_rc$(why $listen_rc);" \
  "$(wc -l </tmp/arrived.jsonl) of $MESSAGES messages;" \
  "$(echo "$t0 $t1 $t2" | awk '{printf "send %.2f s, listen done %.2f s after", $2 - $1, $3 - $1}')"
for f in send listen; do
  [ -s /tmp/$f.err ] && { echo "-- $f's stderr:"; tail -n 20 /tmp/$f.err; }
done
[ "$send_rc" -eq 0 ] && [ "$listen_rc" -eq 0 ]
