#!/usr/bin/env python3
"""Writes vectors.txt beside this file: the pose link's test vectors (docs/protocol.md);
and from them the seed corpora of the link decoder, tests/fuzz/corpus/link_decoder/ (each
vector's frame, and all of them in a row), and of the device's command reader,
tests/fuzz/corpus/link_command/ (the command vectors, damaged frames, and them in a row).

The messages are chosen by hand. Every frame is made by tools/stereohand_link.py's
encoder; before a line is written, the decoded message is checked against the values
chosen here (exact for integers and strings, within the field's resolution for the
rest), so a vector never merely repeats what the decoder happens to print.

    python3 tests/data/link/make_vectors.py          # rewrites vectors.txt and the corpus
"""
import json
import math
import pathlib
import struct
import sys

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[2] / "tools"))
import stereohand_link as link  # noqa: E402

HEADER = """\
# Test vectors of the pose link, protocol version 3 (docs/protocol.md).
# Written by make_vectors.py; edit that, not this file.
#
# One vector a line: NAME HEX JSON, separated by single spaces.
#   HEX   the frame's bytes on the wire, lowercase, the trailing 00 included.
#   JSON  the message that decoding the frame alone (a fresh decoder) yields, as the
#         --json output without "time", "gap" and the totals (crc_errors, malformed,
#         skipped, gaps); `-` where no message comes out.
# Where JSON is `-`, NAME starts with the counter the frame adds 1 to: crc_error_...
# (crc_errors), malformed_..., skipped_... (an unknown type with a good CRC: counted,
# nothing printed); ignored_... adds to no counter.
# Numbers: mm = i16 / 10, rad = i16 / 10000, size = u16 / 10000, confidence = byte / 255
# rounded to 4 decimals, cpu_temp_c = i16 / 100 (-32768: null); f32 fields as the
# shortest decimal that reads back as the same binary32 (822.79041 is sent as 822.7904).
# Strings (firmware, board, camera_trouble) as JSON strings of their UTF-8.
# Compare floats within 1e-3 relative or 1e-4 absolute.
# The unknown-type frames carry type 9 and an arbitrary payload; the Python encoder
# makes them from {"type":"unknown","type_code":9,"seq":...,"t_us":...,"payload_hex":...}.
# command_... frames go from the host to the device; the decoders decode them as well.
"""

STB_RIG = {"width": 640, "height": 480, "fx": 822.79041, "fy": 822.79041,
           "cx": 318.47345, "cy": 250.31296, "baseline_mm": 120.054}

# A left hand at about 400 mm, left of the optical axis, fingers up (y is down):
# palm centre, then little, ring, middle, index, thumb from MCP to tip (STB order).
LEFT_JOINTS = [
    [-62.4, 18.7, 402.3],
    [-95.1, -8.2, 405.6], [-103.4, -38.9, 401.2], [-108.0, -58.3, 398.4], [-111.6, -76.5, 396.9],
    [-75.8, -22.4, 404.1], [-80.2, -60.7, 399.8], [-82.5, -85.3, 396.0], [-84.1, -106.2, 393.7],
    [-55.3, -27.9, 403.5], [-55.9, -70.4, 398.2], [-56.4, -98.1, 394.6], [-56.8, -121.0, 391.8],
    [-34.6, -23.1, 404.8], [-30.2, -62.5, 400.1], [-27.7, -86.9, 397.3], [-25.9, -107.4, 395.0],
    [-22.7, 22.5, 408.9], [-5.3, 4.1, 405.2], [6.8, -12.6, 401.7], [15.2, -28.3, 398.5],
]
# tx ty tz (mm), rx ry rz, then per finger (little .. thumb): base flexion, base
# abduction, middle flexion, distal flexion (rad).
LEFT_POSE = [-62.4, 18.7, 402.3, 0.0523, -0.1745, 0.0871,
             0.1047, -0.0873, 0.2094, 0.1396, 0.0698, -0.0349, 0.1571, 0.1047,
             0.0524, 0.0, 0.1222, 0.0873, 0.0349, 0.0524, 0.0873, 0.0524,
             0.3491, 0.5236, 0.2618, 0.1745]

# Beyond the i16 range: sent clamped to -32768 / 32767.
FAR_JOINTS = [[5000.0, -4000.0, 3276.7], [-3276.8, 3276.8, -3276.9]] + [
    [120.5 + i, -80.25 + i, 1500.0 + 10 * i] for i in range(19)]
FAR_JOINTS_SENT = [[3276.7, -3276.8, 3276.7], [-3276.8, 3276.7, -3276.8]] + [
    [120.5 + i, -80.3 + i, 1500.0 + 10 * i] for i in range(19)]  # -80.25 rounds away from 0
FAR_POSE = [4000.0, -4000.0, 3276.7, 4.0, -3.5, 3.2767] + [-3.2768] * 10 + [0.5] * 10
FAR_POSE_SENT = [3276.7, -3276.8, 3276.7, 3.2767, -3.2768, 3.2767] + [-3.2768] * 10 + [0.5] * 10


def hello(seq, t_us, firmware, board, rig):
    return {"type": "hello", "seq": seq, "t_us": t_us, "protocol": link.VERSION,
            "firmware": firmware, "board": board, **rig}


def hand(seq, t_us, joints, pose, size, side, state, confidence, latency_us):
    return {"type": "hand", "seq": seq, "t_us": t_us, "joints": joints, "pose": pose,
            "size": size, "hand": side, "state": state, "confidence": confidence,
            "latency_us": latency_us}


def status(seq, t_us, counters, latency, cpu_temp_c, camera, device=("ready", 0, 0)):
    state, losses, reopens, trouble = camera
    profile, taken, refused = device
    return {"type": "status", "seq": seq, "t_us": t_us, **dict(zip(link.COUNTERS, counters)),
            "latency_us": dict(zip(link.STAGES, latency)), "cpu_temp_c": cpu_temp_c,
            "camera": state, "camera_losses": losses, "camera_reopens": reopens,
            "profile": profile, "commands_taken": taken, "commands_refused": refused,
            "camera_trouble": trouble}


def command(seq, t_us, name):
    return {"type": "command", "seq": seq, "t_us": t_us, "command": name}


HELLO = hello(1, 1_000_000, "v0.1-12-gabcdef0", "rpi5", STB_RIG)
HAND_LEFT = hand(7, 1_234_567, LEFT_JOINTS, LEFT_POSE, 1.0213, "left", "tracking", 0.8, 31_000)
HAND_ZERO = hand(0, 0, [[0.0] * 3] * 21, [0.0] * 26, 0.0, "left", "searching", 0.0, 0)
STATUS = status(120, 60_000_000, [3600, 3587, 4, 9, 2, 3, 1],
                [[2100, 3400], [8700, 12100], [1500, 2600], [14200, 21800], [27900, 39400]],
                47.25, ("streaming", 1, 1, ""))
STATUS_LOST = status(
    130, 70_000_000, [3900, 3610, 4, 9, 2, 3, 1], [[0, 0]] * 5, 46.5,
    ("lost", 2, 1, "camera lost: /dev/video0: VIDIOC_DQBUF: No such device; reopening in 0.5 s"))
# The longest trouble: 80 bytes of UTF-8, with characters of 2 and 3 bytes and ones JSON escapes.
TROUBLE_80 = 'camera "Straße \\ links" lost: no fresh frame in 1 s — reopening in 4 s ……'
assert len(TROUBLE_80.encode("utf-8")) == link.MAX_TROUBLE

# name, message, what it must decode to where encoding changes it (None: itself)
POSITIVE = [
    ("hello_stb_rig", HELLO, None),
    ("hello_empty_strings",
     hello(2, 2_000_123, "", "", {"width": 320, "height": 240, "fx": 411.3952, "fy": 411.3952,
                                  "cx": 158.98672, "cy": 124.90648, "baseline_mm": 120.054}),
     None),
    ("hand_left_tracking", HAND_LEFT, None),
    ("hand_right_lost_clamped",
     hand(65535, 86_400_123_456_789, FAR_JOINTS, FAR_POSE, 6.5535, "right", "lost", 5 / 255,
          4_294_967_295),
     {"joints": FAR_JOINTS_SENT, "pose": FAR_POSE_SENT, "confidence": 0.0196}),
    ("hand_all_zero_searching", HAND_ZERO, None),
    ("status_cpu_47_25", STATUS, None),
    ("status_no_temperature_no_camera",
     status(121, 61_000_000, [4_294_967_295, 0, 0, 0, 0, 0, 0], [[0, 0]] * 5, None,
            ("none", 0, 0, "")), None),
    ("status_cold_stalled",
     status(5, 5_000_000, [150, 149, 0, 1, 0, 0, 0],
            [[2000, 2100], [9000, 9100], [1400, 1500], [0, 0], [30000, 30100]],
            -12.5, ("stalled", 0, 0, "no fresh frame in 1 s")), None),
    ("status_camera_lost", STATUS_LOST, None),
    ("status_camera_trouble_80",
     status(131, 71_000_000, [3930, 3610, 4, 9, 2, 3, 1], [[0, 0]] * 5, 46.5,
            ("lost", 4_294_967_295, 4_294_967_294, TROUBLE_80)), None),
    ("status_training_commands",
     status(140, 80_000_000, [4000, 3700, 4, 9, 2, 3, 1], [[0, 0]] * 5, 50.0,
            ("none", 0, 0, ""), ("training", 3, 2)), None),
    ("status_untrained_counters_wrap",
     status(141, 81_000_000, [4010, 3710, 4, 9, 2, 3, 1], [[0, 0]] * 5, 50.0,
            ("streaming", 0, 0, ""), ("untrained", 4_294_967_295, 4_294_967_294)), None),
    ("command_train", command(1, 5_000_000, "train"), None),
    ("command_reload", command(2, 6_000_000, "reload"), None),
    ("command_status", command(65535, 0, "status"), None),
]


def _unknown(seq, payload):
    return link.encode({"type": "unknown", "type_code": 9, "seq": seq, "t_us": 9_000_000,
                        "payload_hex": payload.hex()})


def _payload_frame(message, cut=0, extra=b"", version=link.VERSION):
    """The message's frame with its payload cut or extended, the CRC still correct."""
    body = link.cobs_decode(link.encode(message)[:-1])
    payload = body[link.HEADER.size:-link.CRC.size]
    payload = payload[:len(payload) - cut] + extra
    return link.encode_frame(link.TYPE_CODES[message["type"]], message["seq"],
                             message["t_us"], payload, version)


def _bit_flipped(message, at=4):
    """The frame with one bit of its payload flipped: one bit differs on the wire too."""
    wire = link.encode(message)
    body = bytearray(link.cobs_decode(wire[:-1]))
    body[link.HEADER.size + at] ^= 0x08  # a byte neither 0 before nor after
    flipped = link.cobs_encode(bytes(body)) + b"\0"
    differing = sum(bin(a ^ b).count("1") for a, b in zip(wire, flipped))
    assert len(flipped) == len(wire) and differing == 1
    return flipped


def _status_camera(code: int, trouble: bytes, profile: int = 0):
    """STATUS's frame with its camera's and profile's codes and its trouble given as bytes."""
    fields = (bytes([code]) + struct.pack("<II", 1, 1) + bytes([profile]) + struct.pack("<II", 0, 0)
              + bytes([len(trouble)]) + trouble)
    return _payload_frame(STATUS, cut=19, extra=fields)


def _hello_payload(firmware: bytes):
    rig = link.RIG.pack(640, 480, 822.79041, 822.79041, 318.47345, 250.31296, 120.054)
    return bytes([link.VERSION, len(firmware)]) + firmware + b"\x04rpi5" + rig


NEGATIVE = [
    ("ignored_empty", b"\0"),
    ("crc_error_bitflip", _bit_flipped(HAND_LEFT)),
    ("malformed_short_hand", _payload_frame(HAND_LEFT, cut=1)),
    ("malformed_long_hand", _payload_frame(HAND_LEFT, extra=b"\x01")),
    ("malformed_long_status", _payload_frame(STATUS, extra=b"\x01")),
    ("malformed_short_status_trouble", _payload_frame(STATUS_LOST, cut=1)),
    ("malformed_status_trouble_81", _status_camera(2, b"x" * 81)),
    ("malformed_status_trouble_bad_utf8", _status_camera(2, "lost: é".encode("utf-8")[:-1])),
    ("malformed_status_camera_4", _status_camera(4, b"")),
    ("malformed_status_profile_3", _status_camera(0, b"", profile=3)),
    ("malformed_command_code_0", link.encode_frame(4, 3, 3, b"\x00")),
    ("malformed_command_code_4", link.encode_frame(4, 3, 3, b"\x04")),
    ("malformed_command_empty", _payload_frame(command(3, 3, "train"), cut=1)),
    ("malformed_command_long", _payload_frame(command(3, 3, "train"), extra=b"\x01")),
    ("crc_error_command", _bit_flipped(command(3, 3, "train"), at=0)),
    ("malformed_hello_length", _payload_frame(HELLO, cut=1)),
    ("malformed_hello_firmware_41", link.encode_frame(1, 3, 3, _hello_payload(b"v" * 41))),
    ("malformed_hello_bad_utf8", link.encode_frame(1, 3, 3, _hello_payload(b"v0.1-\xff"))),
    ("malformed_hand_state_3",
     _payload_frame(HAND_LEFT, cut=7, extra=bytes([0, 3, 204]) + (31000).to_bytes(4, "little"))),
    ("malformed_version_1", _payload_frame(HELLO, version=1)),
    ("malformed_version_2", _payload_frame(HELLO, version=2)),
    ("malformed_version_2_command", _payload_frame(command(3, 3, "train"), version=2)),
    ("malformed_bad_cobs", bytes([0x20, 1, 2, 3, 4, 5, 0])),
    ("malformed_too_short", link.cobs_encode(bytes([1, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0])
                                             + link.CRC.pack(link.crc32(b"x"))[:3]) + b"\0"),
    ("malformed_over_512", link.cobs_encode(bytes(range(1, 255)) * 2 + bytes(range(1, 7))) + b"\0"),
    ("skipped_unknown_type_9", _unknown(200, b"a later message\x00\x01\x02")),
    ("skipped_unknown_type_9_long", _unknown(201, bytes(range(1, 256)) + bytes(range(1, 46)))),
]


def _close(got, want, path="") -> None:
    """Integers, strings and null exact; floats within half the field's resolution."""
    if isinstance(want, dict):
        assert isinstance(got, dict) and got.keys() == want.keys(), (path, got, want)
        for key in want:
            _close(got[key], want[key], f"{path}.{key}")
    elif isinstance(want, list):
        assert isinstance(got, list) and len(got) == len(want), (path, got, want)
        for i, (g, w) in enumerate(zip(got, want)):
            _close(g, w, f"{path}[{i}]")
    elif isinstance(want, float):
        assert math.isclose(got, want, rel_tol=1e-6, abs_tol=5e-5), (path, got, want)
    else:
        assert got == want and type(got) is type(want), (path, got, want)


PREFIXES = {"crc_error_": "crc_errors", "malformed_": "malformed", "skipped_": "skipped",
            "ignored_": None}


def counter_of(name: str) -> str | None:
    """The counter a negative vector adds 1 to, by its name's prefix."""
    for prefix, counter in PREFIXES.items():
        if name.startswith(prefix):
            return counter
    raise ValueError(f"{name}: a negative vector's name starts with one of {list(PREFIXES)}")


def _decode_alone(wire: bytes):
    decoder = link.Decoder()
    messages = decoder.feed(wire)
    return decoder, messages


def lines() -> list[str]:
    out = HEADER.splitlines()
    for name, message, changes in POSITIVE:
        wire = link.encode(message)
        decoder, messages = _decode_alone(wire)
        assert len(messages) == 1 and not any(decoder.totals().values()), name
        got = link.message_fields(messages[0])
        _close(got, {**message, **(changes or {})}, name)
        out.append(f"{name} {wire.hex()} {json.dumps(got, separators=(',', ':'))}")
    for name, wire in NEGATIVE:
        decoder, messages = _decode_alone(wire)
        counter = counter_of(name)
        assert not messages and sum(decoder.totals().values()) == (counter is not None), name
        assert counter is None or getattr(decoder, counter) == 1, name
        assert len(wire) - 1 <= link.MAX_ENCODED or name == "malformed_over_512", name
        out.append(f"{name} {wire.hex()} -")
    return out


def write_corpus(vector_lines: list[str]) -> None:
    corpus = HERE.parents[1] / "fuzz" / "corpus" / "link_decoder"
    for old in corpus.glob("*.bin"):
        old.unlink()
    frames = [line.split(" ")[:2] for line in vector_lines if not line.startswith("#")]
    for name, wire in frames:
        (corpus / f"{name}.bin").write_bytes(bytes.fromhex(wire))
    (corpus / "all_vectors_in_a_row.bin").write_bytes(b"".join(bytes.fromhex(w) for _, w in frames))
    commands = HERE.parents[1] / "fuzz" / "corpus" / "link_command"
    commands.mkdir(exist_ok=True)
    for old in commands.glob("*.bin"):
        old.unlink()
    chosen = [(name, wire) for name, wire in frames
              if "command" in name or name in ("crc_error_bitflip", "malformed_bad_cobs", "malformed_over_512")]
    for name, wire in chosen:
        (commands / f"{name}.bin").write_bytes(bytes.fromhex(wire))
    (commands / "commands_in_a_row.bin").write_bytes(b"".join(bytes.fromhex(w) for _, w in chosen))


if __name__ == "__main__":
    written = lines()
    (HERE / "vectors.txt").write_text("\n".join(written) + "\n")
    write_corpus(written)
