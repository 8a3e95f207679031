# Guest script for tools/vm-run --preset usb-serial (busybox sh): 64 KiB of random bytes, every byte
# value many times over (0x00, XON/XOFF, ^C, CR, LF among them), written to the gadget's
# /dev/ttyGS0 must arrive unchanged on the host's /dev/ttyACM0. Both ports raw, no echo.
size=${SMOKE_BYTES:-65536}
set -e
stty -F /dev/ttyGS0 raw -echo
stty -F /dev/ttyACM0 raw -echo
head -c "$size" /dev/urandom >sent.bin
# The reader first, holding the port open before a byte is written.
head -c "$size" /dev/ttyACM0 >arrived.bin &
reader=$!
i=0
until ls -l /proc/$reader/fd 2>/dev/null | grep -q ttyACM0; do
  i=$((i + 1)); [ "$i" -lt 100 ] || { echo "smoke: the reader never opened ttyACM0"; exit 1; }
  usleep 50000
done
t0=$(cut -d' ' -f1 /proc/uptime)
cat sent.bin >/dev/ttyGS0
# Bounded wait for the reader: 30 s.
i=0
while kill -0 "$reader" 2>/dev/null; do
  i=$((i + 1))
  if [ "$i" -gt 300 ]; then
    kill "$reader"
    echo "smoke: only $(wc -c <arrived.bin) of $size bytes arrived in 30 s"
    exit 1
  fi
  usleep 100000
done
wait "$reader" || true
t1=$(cut -d' ' -f1 /proc/uptime)
{
  echo "sent $(wc -c <sent.bin) bytes, sha256 $(sha256sum <sent.bin | cut -d' ' -f1)"
  echo "arrived $(wc -c <arrived.bin) bytes, sha256 $(sha256sum <arrived.bin | cut -d' ' -f1)"
  echo "seconds $t0 $t1" | awk '{printf "transfer %.2f s\n", $3 - $2}'
} | tee "$VM_RESULT"
cmp sent.bin arrived.bin && echo "smoke: the bytes arrived unchanged"
