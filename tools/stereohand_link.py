#!/usr/bin/env python3
"""Decoder of the stereohand pose link, version 3 (docs/protocol.md), and encoder of its
commands to the device.

Command line:

    stereohand_link.py [--json] [--baud N] [--messages N] SOURCE

SOURCE is a file, `-` for stdin, a serial device (/dev/ttyACM0, /dev/ttyUSB0, ...) or
`udp:PORT` / `udp:HOST:PORT` (HOST defaults to 0.0.0.0; port 0 picks a free one, which
is reported on stderr). With --json, one JSON object per accepted message as the
protocol's "Decoding" section describes; without it a short line per message. A summary
of the totals goes to stderr at the end.

As a module (standard library only; pyserial is used for serial ports when installed):

    import stereohand_link as link
    decoder = link.Decoder()
    for message in decoder.feed(chunk_of_bytes):      # any split of the stream
        if message["type"] == "hand":
            print(message["seq"], message["joints"][0], message["state"])
    print(decoder.crc_errors, decoder.malformed, decoder.skipped, decoder.gaps)

    wire = link.encode({"type": "status", "seq": 3, "t_us": 10, ...})   # the inverse
    port.write(link.command("train"))   # to the device: train, reload or status

A message is a dict: type, seq, t_us, gap, the type's fields, then the running totals
crc_errors, malformed, skipped and gaps as they were when it was accepted.
"""
from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import socket
import stat
import struct
import sys
import zlib

VERSION = 3
MAX_ENCODED = 512
HEADER = struct.Struct("<BBHQ")
CRC = struct.Struct("<I")
MIN_BODY = HEADER.size + CRC.size
HAND = struct.Struct("<63h26hHBBBI")
STATUS = struct.Struct("<7I10IhBIIBII")
STATUS_FIXED = STATUS.size + 1  # and the trouble's length: payload = 89 + n
RIG = struct.Struct("<HH5f")
HELLO_FIXED = 3 + RIG.size  # version, n, m and the rig: payload = 27 + n + m
MAX_FIRMWARE, MAX_BOARD, MAX_TROUBLE = 40, 32, 80

TYPE_CODES = {"hello": 1, "hand": 2, "status": 3, "command": 4}
TYPE_NAMES = {code: name for name, code in TYPE_CODES.items()}
HANDS = ("left", "right")
STATES = ("searching", "tracking", "lost")
CAMERAS = ("streaming", "stalled", "lost", "none")
PROFILES = ("ready", "training", "untrained")
COMMANDS = ("train", "reload", "status")  # codes 1, 2, 3
STAGES = ("skin", "stereo", "segment", "track", "frame")
COUNTERS = ("frames_in", "frames_out", "dropped_camera", "dropped_pairing",
            "dropped_link", "tracking_losses", "link_drops")
TOTALS = ("crc_errors", "malformed", "skipped", "gaps")
NO_TEMPERATURE = -32768
SEQ_MOD, SEQ_HALF = 65536, 32768
MM, RAD, SIZE, CELSIUS = 10, 10000, 10000, 100


def crc32(data: bytes) -> int:
    """CRC-32/ISO-HDLC, as zlib computes it."""
    return zlib.crc32(data) & 0xFFFFFFFF


def cobs_encode(data: bytes) -> bytes:
    """COBS without the trailing 0x00; a full 254-byte run ends its block (code 0xFF)."""
    out, block = bytearray(), bytearray()
    for byte in data:
        if byte == 0:
            out += bytes([len(block) + 1]) + block
            block.clear()
            continue
        block.append(byte)
        if len(block) == 254:
            out += b"\xff" + block
            block.clear()
    out += bytes([len(block) + 1]) + block
    return bytes(out)


def cobs_decode(data: bytes) -> bytes | None:
    """The body, or None when a code byte is 0 or points past the end."""
    if 0 in data:
        return None
    out, i = bytearray(), 0
    while i < len(data):
        code = data[i]
        end = i + code
        if end > len(data):
            return None
        out += data[i + 1:end]
        i = end
        if code != 0xFF and i < len(data):
            out.append(0)
    return bytes(out)


def _f32(value: float) -> float | None:
    """The shortest decimal that reads back as the same binary32; null for NaN and inf."""
    if not math.isfinite(value):
        return None
    exact = struct.pack("<f", value)
    for digits in range(1, 10):
        short = float(f"{value:.{digits}g}")
        if struct.pack("<f", short) == exact:
            return short
    return value


def _utf8(raw: bytes) -> str | None:
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        return None


def _parse_hello(p: bytes) -> dict | None:
    if len(p) < 2:
        return None
    n = p[1]
    if n > MAX_FIRMWARE or len(p) < 3 + n:
        return None
    m = p[2 + n]
    if m > MAX_BOARD or len(p) != HELLO_FIXED + n + m:
        return None
    firmware, board = _utf8(p[2:2 + n]), _utf8(p[3 + n:3 + n + m])
    if firmware is None or board is None:
        return None
    width, height, *rig = RIG.unpack_from(p, 3 + n + m)
    fx, fy, cx, cy, baseline = (_f32(v) for v in rig)
    return {"protocol": p[0], "firmware": firmware, "board": board, "width": width,
            "height": height, "fx": fx, "fy": fy, "cx": cx, "cy": cy, "baseline_mm": baseline}


def _parse_hand(p: bytes) -> dict | None:
    if len(p) != HAND.size:
        return None
    values = HAND.unpack(p)
    joints, pose = values[:63], values[63:89]
    size, hand, state, confidence, latency = values[89:]
    if hand >= len(HANDS) or state >= len(STATES):
        return None
    return {"joints": [[v / MM for v in joints[i:i + 3]] for i in range(0, 63, 3)],
            "pose": [v / MM for v in pose[:3]] + [v / RAD for v in pose[3:]],
            "size": size / SIZE, "hand": HANDS[hand], "state": STATES[state],
            "confidence": round(confidence / 255, 4), "latency_us": latency}


def _parse_status(p: bytes) -> dict | None:
    if len(p) < STATUS_FIXED:
        return None
    n = p[STATUS.size]
    if n > MAX_TROUBLE or len(p) != STATUS_FIXED + n:
        return None
    values = STATUS.unpack_from(p)
    camera, losses, reopens, profile, taken, refused = values[18:]
    trouble = _utf8(p[STATUS_FIXED:])
    if camera >= len(CAMERAS) or profile >= len(PROFILES) or trouble is None:
        return None
    message = dict(zip(COUNTERS, values[:7]))
    stages = values[7:17]
    message["latency_us"] = {s: [stages[2 * i], stages[2 * i + 1]] for i, s in enumerate(STAGES)}
    temperature = values[17]
    message["cpu_temp_c"] = None if temperature == NO_TEMPERATURE else temperature / CELSIUS
    message.update(camera=CAMERAS[camera], camera_losses=losses, camera_reopens=reopens,
                   profile=PROFILES[profile], commands_taken=taken, commands_refused=refused,
                   camera_trouble=trouble)
    return message


def _parse_command(p: bytes) -> dict | None:
    if len(p) != 1 or not 1 <= p[0] <= len(COMMANDS):
        return None
    return {"command": COMMANDS[p[0] - 1]}


PARSERS = {1: _parse_hello, 2: _parse_hand, 3: _parse_status, 4: _parse_command}


class Decoder:
    """The stream decoder: feed it bytes in any split, it returns the accepted messages."""

    def __init__(self) -> None:
        self.crc_errors = self.malformed = self.skipped = self.gaps = 0
        self.accepted = 0
        self.restarts = 0  # sequence numbers behind, repeated or far ahead: not in the JSON
        self._frame = bytearray()
        self._oversize = False
        self._last_seq: int | None = None

    @property
    def pending(self) -> int:
        """Bytes of an unfinished frame (no 0x00 yet)."""
        return len(self._frame)

    def feed(self, data: bytes) -> list[dict]:
        return list(self.iter_feed(data))

    def iter_feed(self, data: bytes):
        """As feed, lazily: a caller that stops early leaves the rest of data unread."""
        data = bytes(data)
        start = 0
        while (end := data.find(0, start)) >= 0:
            self._gather(data[start:end])
            start = end + 1
            message = self._end_frame()
            if message is not None:
                yield message
        self._gather(data[start:])

    def totals(self) -> dict:
        return {name: getattr(self, name) for name in TOTALS}

    def _gather(self, chunk: bytes) -> None:
        # An over-long frame is only remembered as such: a stream without 0x00 costs no memory.
        if self._oversize or len(self._frame) + len(chunk) > MAX_ENCODED:
            self._oversize = True
            self._frame.clear()
        else:
            self._frame += chunk

    def _end_frame(self) -> dict | None:
        frame, oversize = bytes(self._frame), self._oversize
        self._frame.clear()
        self._oversize = False
        if oversize:
            return self._reject("malformed")
        if not frame:
            return None
        return self._decode(frame)

    def _decode(self, frame: bytes) -> dict | None:
        body = cobs_decode(frame)
        if body is None or len(body) < MIN_BODY:
            return self._reject("malformed")
        (crc,) = CRC.unpack_from(body, len(body) - CRC.size)
        if crc32(body[:-CRC.size]) != crc:
            return self._reject("crc_errors")
        version, type_code, seq, t_us = HEADER.unpack_from(body)
        if version != VERSION:
            return self._reject("malformed")
        parse = PARSERS.get(type_code)
        if parse is None:
            self._gap(seq)  # delivered intact, so not lost: it only moves the sequence on
            return self._reject("skipped")
        fields = parse(body[HEADER.size:-CRC.size])
        if fields is None:
            return self._reject("malformed")
        gap = self._gap(seq)
        self.accepted += 1
        return {"type": TYPE_NAMES[type_code], "seq": seq, "t_us": t_us, "gap": gap,
                **fields, **self.totals()}

    def _reject(self, counter: str) -> None:
        setattr(self, counter, getattr(self, counter) + 1)

    def _gap(self, seq: int) -> int:
        last, self._last_seq = self._last_seq, seq
        if last is None:
            return 0
        ahead = (seq - last) % SEQ_MOD
        if not 1 <= ahead <= SEQ_HALF:
            self.restarts += 1
            return 0
        self.gaps += ahead - 1
        return ahead - 1


def message_fields(message: dict) -> dict:
    """A message without the receiver's additions (time, gap, totals): what the sender sent."""
    return {k: v for k, v in message.items() if k not in ("time", "gap") + TOTALS}


# Encoding: the inverse of the decoder, for tests and simulators.

def _round(value: float) -> int:
    """Half away from zero, as C's lround."""
    return int(math.copysign(math.floor(abs(value) + 0.5), value))


def _i16(value: float, scale: int) -> int:
    return max(-32768, min(32767, _round(value * scale)))


def _text(value: str, limit: int, what: str) -> bytes:
    raw = value.encode("utf-8")
    if len(raw) > limit:
        raise ValueError(f"{what} is {len(raw)} bytes, at most {limit}")
    return bytes([len(raw)]) + raw


def _hello_payload(m: dict) -> bytes:
    rig = RIG.pack(m["width"], m["height"], m["fx"], m["fy"], m["cx"], m["cy"], m["baseline_mm"])
    return (bytes([m.get("protocol", VERSION)]) + _text(m["firmware"], MAX_FIRMWARE, "firmware")
            + _text(m["board"], MAX_BOARD, "board") + rig)


def _hand_payload(m: dict) -> bytes:
    joints = [_i16(v, MM) for joint in m["joints"] for v in joint]
    pose = [_i16(v, MM) for v in m["pose"][:3]] + [_i16(v, RAD) for v in m["pose"][3:]]
    if len(joints) != 63 or len(pose) != 26:
        raise ValueError("a hand has 21 joints of 3 coordinates and 26 pose parameters")
    size = max(0, min(65535, _round(m["size"] * SIZE)))
    confidence = max(0, min(255, _round(m["confidence"] * 255)))
    return HAND.pack(*joints, *pose, size, HANDS.index(m["hand"]), STATES.index(m["state"]),
                     confidence, m["latency_us"])


def _status_payload(m: dict) -> bytes:
    stages = [v for s in STAGES for v in m["latency_us"][s]]
    t = m["cpu_temp_c"]
    temperature = NO_TEMPERATURE if t is None else max(-32767, min(32767, _round(t * CELSIUS)))
    return (STATUS.pack(*(m[c] for c in COUNTERS), *stages, temperature, CAMERAS.index(m["camera"]),
                        m["camera_losses"], m["camera_reopens"], PROFILES.index(m["profile"]),
                        m["commands_taken"], m["commands_refused"])
            + _text(m["camera_trouble"], MAX_TROUBLE, "camera trouble"))


def _command_payload(m: dict) -> bytes:
    if m["command"] not in COMMANDS:
        raise ValueError(f"unknown command {m['command']!r}, expected one of {', '.join(COMMANDS)}")
    return bytes([COMMANDS.index(m["command"]) + 1])


PAYLOADS = {"hello": _hello_payload, "hand": _hand_payload, "status": _status_payload,
            "command": _command_payload}


def encode_frame(type_code: int, seq: int, t_us: int, payload: bytes,
                 version: int = VERSION) -> bytes:
    """A frame on the wire, 0x00 included, of any type and version."""
    try:
        body = HEADER.pack(version, type_code, seq, t_us) + payload
    except struct.error as e:
        raise ValueError(f"header out of range: {e}") from None
    body += CRC.pack(crc32(body))
    return cobs_encode(body) + b"\0"


def encode(message: dict) -> bytes:
    """A message dict (as decoded; gap, time and totals ignored) as a frame on the wire.

    {"type": "unknown", "type_code": N, "payload_hex": ...} makes a frame of another type.
    """
    kind = message["type"]
    try:
        if kind == "unknown":
            type_code, payload = message["type_code"], bytes.fromhex(message["payload_hex"])
        else:
            type_code, payload = TYPE_CODES[kind], PAYLOADS[kind](message)
    except struct.error as e:
        raise ValueError(f"{kind}: a field out of range: {e}") from None
    return encode_frame(type_code, message["seq"], message["t_us"], payload)


def command(name: str, seq: int = 0, t_us: int = 0) -> bytes:
    """A command to the device (train, reload or status) on the wire, 0x00 included."""
    return encode({"type": "command", "seq": seq, "t_us": t_us, "command": name})


# The command line.

def _utc_now() -> str:
    now = datetime.datetime.now(datetime.timezone.utc)
    return now.isoformat(timespec="milliseconds").replace("+00:00", "Z")


def to_json(message: dict) -> str:
    return json.dumps({"time": _utc_now(), **message}, separators=(",", ":"), allow_nan=False)


def _xyz(p: list) -> str:
    return "(" + ", ".join(f"{v:.1f}" for v in p) + ")"


def to_line(m: dict) -> str:
    head = f"{m['type']:<6} seq {m['seq']:5d}  t {m['t_us'] / 1e6:.6f} s"
    if m["type"] == "hello":
        body = (f"firmware {m['firmware']!r} board {m['board']!r}  {m['width']}x{m['height']}"
                f"  fx {m['fx']} fy {m['fy']} cx {m['cx']} cy {m['cy']}"
                f"  baseline {m['baseline_mm']} mm")
    elif m["type"] == "hand":
        body = (f"{m['hand']} {m['state']}  confidence {m['confidence']:.2f}"
                f"  size {m['size']:.4f}  palm {_xyz(m['joints'][0])} mm"
                f"  latency {m['latency_us'] / 1000:.1f} ms")
    elif m["type"] == "command":
        body = m["command"]
    else:
        frame = m["latency_us"]["frame"]
        t = m["cpu_temp_c"]
        body = (f"frames in {m['frames_in']} out {m['frames_out']}  dropped camera "
                f"{m['dropped_camera']} pairing {m['dropped_pairing']} link {m['dropped_link']}"
                f"  losses {m['tracking_losses']}  link drops {m['link_drops']}  frame p50 "
                f"{frame[0] / 1000:.1f} ms max {frame[1] / 1000:.1f} ms"
                f"  cpu {'-' if t is None else f'{t:.2f} C'}  camera {m['camera']} (lost "
                f"{m['camera_losses']}, reopened {m['camera_reopens']})"
                + (f": {m['camera_trouble']}" if m["camera_trouble"] else "")
                + f"  profile {m['profile']}  commands {m['commands_taken']}"
                f" (refused {m['commands_refused']})")
    gap = f"  gap {m['gap']}" if m["gap"] else ""
    return f"{head}  {body}{gap}"


def _read_fd(fd: int):
    while chunk := os.read(fd, 4096):
        yield chunk


def _udp(spec: str):
    host, _, port = spec.rpartition(":")
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind((host or "0.0.0.0", int(port)))
    bound = sock.getsockname()
    print(f"stereohand_link: listening on udp {bound[0]}:{bound[1]}", file=sys.stderr, flush=True)
    with sock:
        while True:
            yield sock.recv(65536)


def _serial_pyserial(serial, path: str, baud: int):
    with serial.Serial(path, baud, timeout=0.5) as port:
        _reading(path, baud, "pyserial")
        while True:
            yield port.read(max(1, port.in_waiting))


def _serial_termios(path: str, baud: int):
    import termios
    import tty
    speed = getattr(termios, f"B{baud}", None)
    if speed is None:
        raise SystemExit(f"stereohand_link: {baud} baud is not supported here")
    fd = os.open(path, os.O_RDONLY | os.O_NOCTTY)
    saved = termios.tcgetattr(fd)
    try:
        tty.setraw(fd)
        attrs = termios.tcgetattr(fd)
        attrs[2] |= termios.CLOCAL | termios.CREAD  # no modem lines on a USB adapter
        attrs[4] = attrs[5] = speed
        termios.tcsetattr(fd, termios.TCSANOW, attrs)
        _reading(path, baud, "termios")
        yield from _read_fd(fd)
    finally:
        termios.tcsetattr(fd, termios.TCSANOW, saved)
        os.close(fd)


def _reading(path: str, baud: int, how: str) -> None:
    # Said once the port is set up: bytes sent before it may have met a cooked tty.
    print(f"stereohand_link: reading {path} at {baud} baud ({how})", file=sys.stderr, flush=True)


def _serial(path: str, baud: int):
    try:
        import serial
    except ImportError:
        return _serial_termios(path, baud)
    return _serial_pyserial(serial, path, baud)


def _file(path: str):
    with open(path, "rb", buffering=0) as f:
        yield from _read_fd(f.fileno())


def chunks(source: str, baud: int):
    """The bytes of SOURCE, as they come."""
    if source == "-":
        return _read_fd(sys.stdin.fileno())
    if source.startswith("udp:"):
        return _udp(source[4:])
    if stat.S_ISCHR(os.stat(source).st_mode) and _is_tty(source):
        return _serial(source, baud)
    return _file(source)


def _is_tty(path: str) -> bool:
    fd = os.open(path, os.O_RDONLY | os.O_NOCTTY | os.O_NONBLOCK)
    try:
        return os.isatty(fd)
    finally:
        os.close(fd)


def _summary(decoder: Decoder) -> str:
    text = f"stereohand_link: messages={decoder.accepted} " + " ".join(
        f"{k}={v}" for k, v in decoder.totals().items())
    return text + (f" unfinished={decoder.pending}" if decoder.pending else "")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Decodes the stereohand pose link.")
    parser.add_argument("--json", action="store_true", help="one JSON object per message")
    parser.add_argument("--baud", type=int, default=115200, help="serial ports (default 115200)")
    parser.add_argument("--messages", type=int, default=0, help="stop after N messages")
    parser.add_argument("source", help="a file, - for stdin, a tty, or udp:[HOST:]PORT")
    args = parser.parse_args(argv)
    decoder, shown = Decoder(), 0
    show = to_json if args.json else to_line
    try:
        for chunk in chunks(args.source, args.baud):
            for message in decoder.iter_feed(chunk):
                print(show(message), flush=True)
                shown += 1
                if shown == args.messages:
                    return 0
    except KeyboardInterrupt:
        pass
    except BrokenPipeError:
        # The reader left: point stdout at /dev/null so the exit's flush cannot fail again.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError) as e:  # a missing file, a busy port, udp:notaport
        print(f"stereohand_link: {args.source}: {e}", file=sys.stderr)
        return 1
    finally:
        print(_summary(decoder), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
