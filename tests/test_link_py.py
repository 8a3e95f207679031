#!/usr/bin/env python3
"""Tests of tools/stereohand_link.py against docs/protocol.md and tests/data/link/vectors.txt."""
import datetime
import json
import math
import os
import pathlib
import random
import re
import selectors
import socket
import subprocess
import sys
import tempfile
import time
import unittest

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
ROOT = pathlib.Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "tools" / "stereohand_link.py"
VECTORS = ROOT / "tests" / "data" / "link" / "vectors.txt"
sys.path.insert(0, str(SCRIPT.parent))
sys.path.insert(0, str(VECTORS.parent))
import make_vectors  # noqa: E402
import stereohand_link as link  # noqa: E402

TOTALS = ("crc_errors", "malformed", "skipped", "gaps")
COUNTER_OF_PREFIX = {"crc_error_": "crc_errors", "malformed_": "malformed",
                     "skipped_": "skipped", "ignored_": None}
CLI_TIMEOUT_S = 30


def read_vectors():
    """[(name, wire bytes, expected dict or None)] in file order."""
    vectors = []
    for line in VECTORS.read_text().splitlines():
        if not line.strip() or line.startswith("#"):
            continue
        name, wire, expected = line.split(" ", 2)
        vectors.append((name, bytes.fromhex(wire), None if expected == "-" else json.loads(expected)))
    return vectors


def counter_of(name):
    for prefix, counter in COUNTER_OF_PREFIX.items():
        if name.startswith(prefix):
            return counter
    raise AssertionError(f"{name}: a vector without a message names its counter")


def assert_close(test, got, want, path="message"):
    """Exact for integers, strings and null; floats within 1e-3 relative or 1e-4 absolute."""
    if isinstance(want, dict):
        test.assertIsInstance(got, dict, path)
        test.assertEqual(list(got), list(want), path)
        for key in want:
            assert_close(test, got[key], want[key], f"{path}.{key}")
    elif isinstance(want, list):
        test.assertIsInstance(got, list, path)
        test.assertEqual(len(got), len(want), path)
        for i, (g, w) in enumerate(zip(got, want)):
            assert_close(test, g, w, f"{path}[{i}]")
    elif isinstance(want, float):
        test.assertIsInstance(got, (int, float), path)
        test.assertTrue(math.isclose(got, want, rel_tol=1e-3, abs_tol=1e-4), f"{path}: {got} != {want}")
    else:
        test.assertEqual(type(got), type(want), path)
        test.assertEqual(got, want, path)


def expected_gap(last, seq):
    """The spec's rule: numbers skipped; behind, repeated or over 32768 ahead is a restart."""
    if last is None:
        return 0
    ahead = (seq - last) % 65536
    return ahead - 1 if 1 <= ahead <= 32768 else 0


def header_seq(wire):
    return link.HEADER.unpack_from(link.cobs_decode(wire[:-1]))[2]


class Primitives(unittest.TestCase):
    def test_crc_check_value(self):
        self.assertEqual(link.crc32(b"123456789"), 0xCBF43926)

    def test_cobs_small_cases(self):
        # Cases from the COBS paper's description: each zero becomes the distance to the next.
        self.assertEqual(link.cobs_encode(b""), b"\x01")
        self.assertEqual(link.cobs_encode(b"\x00"), b"\x01\x01")
        self.assertEqual(link.cobs_encode(b"\x11\x22\x00\x33"), b"\x03\x11\x22\x02\x33")
        run = bytes(range(1, 255))
        self.assertEqual(link.cobs_encode(run), b"\xff" + run + b"\x01")
        self.assertEqual(link.cobs_decode(b"\xff" + run), run)  # without the final 01 too

    def test_cobs_round_trip(self):
        rng = random.Random(7)
        for _ in range(300):
            data = bytes(rng.choice((0, 0, 1, 255, rng.randrange(256)))
                         for _ in range(rng.randrange(700)))
            encoded = link.cobs_encode(data)
            self.assertNotIn(0, encoded)
            self.assertEqual(link.cobs_decode(encoded), data)

    def test_cobs_rejects(self):
        self.assertIsNone(link.cobs_decode(b"\x05\x01\x02"))  # the code points past the end
        self.assertIsNone(link.cobs_decode(b"\x02\x00"))


class Vectors(unittest.TestCase):
    def setUp(self):
        self.vectors = read_vectors()

    def test_the_file_has_every_kind(self):
        names = [name for name, _, _ in self.vectors]
        for prefix in ("hello_", "hand_", "status_", "crc_error_", "malformed_", "skipped_"):
            self.assertTrue(any(n.startswith(prefix) for n in names), prefix)
        self.assertEqual(len(set(names)), len(names), "names are unique")

    def test_decode_each_alone(self):
        for name, wire, expected in self.vectors:
            with self.subTest(name):
                decoder = link.Decoder()
                messages = decoder.feed(wire)
                if expected is None:
                    self.assertEqual(messages, [])
                    counter = counter_of(name)
                    want = {t: int(t == counter) for t in TOTALS}
                    self.assertEqual(decoder.totals(), want)
                    continue
                self.assertEqual(len(messages), 1)
                self.assertEqual(decoder.totals(), dict.fromkeys(TOTALS, 0))
                self.assertEqual(messages[0]["gap"], 0)
                assert_close(self, link.message_fields(messages[0]), expected)

    def test_decode_byte_by_byte(self):
        for name, wire, expected in self.vectors:
            with self.subTest(name):
                decoder = link.Decoder()
                messages = [m for b in wire for m in decoder.feed(bytes([b]))]
                self.assertEqual(len(messages), int(expected is not None))
                if expected is not None:
                    assert_close(self, link.message_fields(messages[0]), expected)

    def test_encode_gives_the_wire_bytes(self):
        for name, wire, expected in self.vectors:
            if expected is not None:
                with self.subTest(name):
                    self.assertEqual(link.encode(expected).hex(), wire.hex())

    def test_the_file_is_what_the_generator_writes(self):
        self.assertEqual(make_vectors.lines(), VECTORS.read_text().splitlines())


def _message(kind, seq, t_us, rng):
    if kind == "hello":
        return {"type": "hello", "seq": seq, "t_us": t_us, "protocol": link.VERSION,
                "firmware": "v" * rng.randrange(41), "board": "b" * rng.randrange(33),
                "width": rng.randrange(65536), "height": rng.randrange(65536),
                "fx": rng.uniform(100, 2000), "fy": rng.uniform(100, 2000), "cx": rng.uniform(0, 640),
                "cy": rng.uniform(0, 480), "baseline_mm": rng.uniform(10, 200)}
    if kind == "command":
        return {"type": "command", "seq": seq, "t_us": t_us, "command": rng.choice(link.COMMANDS)}
    if kind == "hand":
        coordinate = lambda: rng.choice((0.0, rng.uniform(-3300, 3300)))  # noqa: E731
        return {"type": "hand", "seq": seq, "t_us": t_us,
                "joints": [[coordinate() for _ in range(3)] for _ in range(21)],
                "pose": [coordinate() for _ in range(3)] + [rng.uniform(-3.3, 3.3) for _ in range(23)],
                "size": rng.uniform(0, 6.5), "hand": rng.choice(link.HANDS),
                "state": rng.choice(link.STATES), "confidence": rng.random(),
                "latency_us": rng.randrange(2**32)}
    return {"type": "status", "seq": seq, "t_us": t_us,
            **{c: rng.randrange(2**32) for c in link.COUNTERS},
            "latency_us": {s: [rng.randrange(2**32), rng.randrange(2**32)] for s in link.STAGES},
            "cpu_temp_c": rng.choice((None, rng.uniform(-40, 120))),
            "camera": rng.choice(link.CAMERAS), "camera_losses": rng.randrange(2**32),
            "camera_reopens": rng.randrange(2**32), "profile": rng.choice(link.PROFILES),
            "commands_taken": rng.randrange(2**32), "commands_refused": rng.randrange(2**32),
            "camera_trouble": rng.choice(("", "é" * rng.randrange(41), "\0\"" * rng.randrange(41)))}


def _wire_of(kind, seq, t_us, rng):
    if kind == "unknown":
        payload = bytes(rng.randrange(256) for _ in range(rng.randrange(300)))
        return link.encode_frame(rng.randrange(5, 256), seq, t_us, payload)
    return link.encode(_message(kind, seq, t_us, rng))


class Corruption(unittest.TestCase):
    """Random damage to a stream of frames: only the damaged frames may be lost."""
    CASES = 600

    def _stream(self, rng):
        kinds = rng.choices(("hello", "hand", "status", "command", "unknown"), (2, 6, 2, 1, 1),
                            k=rng.randrange(2, 8))
        seq = rng.randrange(65536)
        wires = [_wire_of(k, (seq + i) % 65536, 1000 * i, rng) for i, k in enumerate(kinds)]
        sent = [None] * len(wires)
        for i, wire in enumerate(wires):
            messages = link.Decoder().feed(wire)
            if messages:
                sent[i] = link.message_fields(messages[0])
        # One (byte, frame, is its delimiter) per byte: damage is charged to the frames it hits.
        tagged = [(b, i, j == len(w) - 1) for i, w in enumerate(wires) for j, b in enumerate(w)]
        return sent, tagged

    @staticmethod
    def _damage(rng, tagged, lost):
        op = rng.choice(("flip", "drop", "insert", "truncate", "join", "glue"))
        ends = [k for k, t in enumerate(tagged) if t[2]]
        if op == "glue" and ends:
            k = rng.choice(ends)
            lost.update((tagged[k][1], tagged[k][1] + 1))
            del tagged[k]
            return
        k = rng.randrange(len(tagged))
        byte, frame, delimiter = tagged[k]
        if op in ("flip", "drop"):
            lost.update((frame, frame + 1) if delimiter else (frame,))
            if op == "flip":
                tagged[k] = (byte ^ (1 << rng.randrange(8)), frame, False)
            else:
                del tagged[k]
        elif op == "insert":
            lost.add(frame)
            junk = [rng.choice((0, rng.randrange(256))) for _ in range(rng.randrange(1, 9))]
            tagged[k:k] = [(b, frame, False) for b in junk]
        elif op == "truncate":
            lost.update(t[1] for t in tagged[k:])
            del tagged[k:]
        else:  # join mid-stream
            lost.update(t[1] for t in tagged[:k + 1])
            del tagged[:k]

    def test_corrupt_frames_are_never_accepted_and_only_they_are_lost(self):
        rng = random.Random(20240601)
        for case in range(self.CASES):
            sent, tagged = self._stream(rng)
            lost = set()
            for _ in range(rng.choice((1, 1, 1, 2, 3))):
                if tagged:
                    self._damage(rng, tagged, lost)
            data = bytes(t[0] for t in tagged)
            decoder = link.Decoder()
            cuts = sorted(rng.sample(range(len(data) + 1), min(3, len(data) + 1)))
            got = [link.message_fields(m) for a, b in zip([0] + cuts, cuts + [len(data)])
                   for m in decoder.feed(data[a:b])]
            expected = [m for i, m in enumerate(sent) if m is not None and i not in lost]
            self.assertTrue(self._is_subsequence(got, [m for m in sent if m is not None]),
                            f"case {case}: an accepted message was not sent, or out of order")
            self.assertTrue(self._is_subsequence(expected, got), f"case {case}: a whole frame lost")

    def test_clean_streams_lose_nothing(self):
        rng = random.Random(5)
        for _ in range(50):
            sent, tagged = self._stream(rng)
            decoder = link.Decoder()
            data = bytes(t[0] for t in tagged)
            got = [link.message_fields(m) for b in range(0, len(data), 37) for m in decoder.feed(data[b:b + 37])]
            self.assertEqual(got, [m for m in sent if m is not None])
            self.assertEqual((decoder.crc_errors, decoder.malformed, decoder.gaps), (0, 0, 0))

    def test_noise_is_never_accepted(self):
        rng = random.Random(11)
        decoder = link.Decoder()
        for _ in range(200):
            noise = bytes(rng.choice((0, rng.randrange(256))) for _ in range(rng.randrange(1, 800)))
            self.assertEqual(decoder.feed(noise), [])

    @staticmethod
    def _is_subsequence(short, long):
        it = iter(long)
        return all(any(s == m for m in it) for s in short)


class Sequence(unittest.TestCase):
    def _gaps(self, seqs, decoder=None):
        decoder = decoder or link.Decoder()
        gaps = []
        for seq in seqs:
            wire = link.encode({"type": "status", "seq": seq, "t_us": 0,
                                **dict.fromkeys(link.COUNTERS, 0),
                                "latency_us": {s: [0, 0] for s in link.STAGES}, "cpu_temp_c": None,
                                "camera": "none", "camera_losses": 0, "camera_reopens": 0,
                                "profile": "ready", "commands_taken": 0, "commands_refused": 0,
                                "camera_trouble": ""})
            (message,) = decoder.feed(wire)
            gaps.append(message["gap"])
        return gaps, decoder

    def test_gaps_and_restarts(self):
        seqs = [10, 11, 15, 14, 20, 20, 65534, 1, 2, 32770, 32771, 0, 32769]
        gaps, decoder = self._gaps(seqs)
        want = [expected_gap(a, b) for a, b in zip([None] + seqs, seqs)]
        self.assertEqual(gaps, want)
        self.assertEqual(want, [0, 0, 3, 0, 5, 0, 0, 2, 0, 32767, 0, 32764, 0])
        self.assertEqual(decoder.gaps, sum(want))

    def test_an_unknown_type_moves_the_sequence_on(self):
        decoder = link.Decoder()
        self._gaps([100], decoder)
        self.assertEqual(decoder.feed(link.encode_frame(9, 101, 0, b"later")), [])
        self.assertEqual(decoder.skipped, 1)
        self.assertEqual(self._gaps([102], decoder)[0], [0])
        self.assertEqual(decoder.feed(link.encode_frame(9, 110, 0, b"later")), [])
        self.assertEqual(decoder.gaps, 7, "messages lost before an unknown one are gaps too")


class Encoder(unittest.TestCase):
    def test_out_of_range_raises(self):
        (name, _, hello), = [v for v in read_vectors() if v[0] == "hello_stb_rig"]
        with self.assertRaises(ValueError):
            link.encode({**hello, "firmware": "x" * 41})
        with self.assertRaises(ValueError):
            link.encode({**hello, "board": "é" * 17})  # 34 bytes of UTF-8
        with self.assertRaises(ValueError):
            link.encode({**hello, "seq": 65536})
        (name, _, status), = [v for v in read_vectors() if v[0] == "status_camera_trouble_80"]
        with self.assertRaises(ValueError):
            link.encode({**status, "camera_trouble": status["camera_trouble"] + "x"})

    def test_commands(self):
        (message,) = link.Decoder().feed(link.command("reload", seq=4, t_us=5))
        self.assertEqual(link.message_fields(message),
                         {"type": "command", "seq": 4, "t_us": 5, "command": "reload"})
        self.assertEqual(len(link.command("train")), 19)
        with self.assertRaises(ValueError):
            link.command("dance")

    def test_clamps(self):
        (name, _, hand), = [v for v in read_vectors() if v[0] == "hand_left_tracking"]
        far = {**hand, "joints": [[1e6, -1e6, 0.0]] * 21, "confidence": 2.0, "size": 10.0}
        (message,) = link.Decoder().feed(link.encode(far))
        self.assertEqual(message["joints"][5], [3276.7, -3276.8, 0.0])
        self.assertEqual((message["confidence"], message["size"]), (1.0, 6.5535))


def run_cli(*args, data=None):
    return subprocess.run([sys.executable, str(SCRIPT), *args], input=data, capture_output=True,
                          timeout=CLI_TIMEOUT_S, check=False)


def parse_summary(stderr):
    line = stderr.decode().strip().splitlines()[-1]
    return {k: int(v) for k, v in re.findall(r"(\w+)=(\d+)", line)}


class Cli(unittest.TestCase):
    TIME = re.compile(r"^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z$")

    def setUp(self):
        self.vectors = read_vectors()
        self.data = b"".join(wire for _, wire, _ in self.vectors)

    def _expected_lines(self):
        """(expected message, gap, totals) per positive vector, following the stream's order."""
        totals, last, out = dict.fromkeys(TOTALS, 0), None, []
        for name, wire, expected in self.vectors:
            if expected is None:
                counter = counter_of(name)
                if counter:
                    totals[counter] += 1
                if counter == "skipped":  # received, so it moves the sequence on
                    totals["gaps"] += expected_gap(last, header_seq(wire))
                    last = header_seq(wire)
                continue
            gap = expected_gap(last, expected["seq"])
            last = expected["seq"]
            totals["gaps"] += gap
            out.append((expected, gap, dict(totals)))
        return out, totals

    def _check_json_lines(self, stdout, expected_lines):
        lines = stdout.decode().splitlines()
        self.assertEqual(len(lines), len(expected_lines))
        now = datetime.datetime.now(datetime.timezone.utc)
        for line, (expected, gap, totals) in zip(lines, expected_lines):
            got = json.loads(line)
            keys = list(got)
            self.assertEqual(keys[:5], ["time", "type", "seq", "t_us", "gap"])
            self.assertEqual(keys[-4:], list(TOTALS))
            self.assertRegex(got["time"], self.TIME)
            sent = datetime.datetime.fromisoformat(got["time"].replace("Z", "+00:00"))
            self.assertLess(abs((now - sent).total_seconds()), 60)
            self.assertEqual(got["gap"], gap)
            self.assertEqual({t: got[t] for t in TOTALS}, totals)
            assert_close(self, link.message_fields(got), expected)

    def test_json_from_a_file(self):
        expected_lines, totals = self._expected_lines()
        with tempfile.NamedTemporaryFile(suffix=".bin") as f:
            f.write(self.data)
            f.flush()
            result = run_cli("--json", f.name)
        self.assertEqual(result.returncode, 0, result.stderr)
        self._check_json_lines(result.stdout, expected_lines)
        self.assertEqual(parse_summary(result.stderr), {"messages": len(expected_lines), **totals})

    def test_stdin_and_messages_limit(self):
        expected_lines, _ = self._expected_lines()
        result = run_cli("--json", "--messages", "2", "-", data=self.data)
        self.assertEqual(result.returncode, 0, result.stderr)
        self._check_json_lines(result.stdout, expected_lines[:2])
        self.assertEqual(parse_summary(result.stderr)["messages"], 2)

    def test_human_lines(self):
        expected_lines, _ = self._expected_lines()
        result = run_cli("-", data=self.data)
        self.assertEqual(result.returncode, 0, result.stderr)
        lines = result.stdout.decode().splitlines()
        self.assertEqual([ln.split()[0] for ln in lines], [e["type"] for e, _, _ in expected_lines])
        for line, (expected, _, _) in zip(lines, expected_lines):
            self.assertIn(f"seq {expected['seq']:5d}", line)

    def test_a_missing_file_fails(self):
        result = run_cli("--json", str(ROOT / "no-such-file.bin"))
        self.assertNotEqual(result.returncode, 0)
        self.assertEqual(result.stdout, b"")

    def test_udp(self):
        positives = [(wire, expected) for _, wire, expected in self.vectors if expected][:3]
        proc = subprocess.Popen([sys.executable, str(SCRIPT), "--json", "--messages", "3",
                                 "udp:127.0.0.1:0"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        try:
            port = int(self._stderr_line(proc, r"listening on udp [\d.]+:(\d+)").group(1))
            with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
                first = positives[0][0]
                sock.sendto(first[:10], ("127.0.0.1", port))  # one frame in two datagrams
                sock.sendto(first[10:], ("127.0.0.1", port))
                for wire, _ in positives[1:]:
                    sock.sendto(wire, ("127.0.0.1", port))
            stdout, stderr = proc.communicate(timeout=CLI_TIMEOUT_S)
        finally:
            self._end(proc)
        self.assertEqual(proc.returncode, 0, stderr)
        lines = [json.loads(ln) for ln in stdout.decode().splitlines()]
        self.assertEqual(len(lines), 3)
        for got, (_, expected) in zip(lines, positives):
            assert_close(self, link.message_fields(got), expected)

    def test_a_serial_port(self):
        """A pseudo-terminal stands for the UART: raw mode and the baud rate must be accepted."""
        positives = [(wire, expected) for _, wire, expected in self.vectors if expected][:2]
        master, slave = os.openpty()
        proc = subprocess.Popen([sys.executable, str(SCRIPT), "--json", "--messages", "2",
                                 "--baud", "921600", os.ttyname(slave)],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        try:
            self._stderr_line(proc, r"reading \S+ at 921600 baud")
            os.write(master, b"".join(wire for wire, _ in positives))
            stdout, stderr = proc.communicate(timeout=CLI_TIMEOUT_S)
        finally:
            self._end(proc)
            os.close(master)
            os.close(slave)
        self.assertEqual(proc.returncode, 0, stderr)
        lines = [json.loads(ln) for ln in stdout.decode().splitlines()]
        self.assertEqual(len(lines), 2)
        for got, (_, expected) in zip(lines, positives):
            assert_close(self, link.message_fields(got), expected)

    @staticmethod
    def _end(proc):
        if proc.poll() is None:
            proc.kill()
            proc.communicate()

    @staticmethod
    def _stderr_line(proc, pattern):
        """The match of pattern in the decoder's stderr, waited for at most CLI_TIMEOUT_S."""
        deadline = time.monotonic() + CLI_TIMEOUT_S
        with selectors.DefaultSelector() as selector:
            selector.register(proc.stderr, selectors.EVENT_READ)
            while time.monotonic() < deadline:
                if selector.select(timeout=deadline - time.monotonic()):
                    line = proc.stderr.readline().decode()
                    found = re.search(pattern, line)
                    if found:
                        return found
                    if not line:
                        break
        raise AssertionError(f"the decoder did not say {pattern!r}")


if __name__ == "__main__":
    unittest.main()
