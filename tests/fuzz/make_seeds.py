#!/usr/bin/env python3
"""Writes the hand-made seed inputs of tests/fuzz/corpus/<target>/ (run from the
repository root; the committed corpus holds its output plus the inputs a run
of tools/fuzz added after minimisation, see docs/fuzzing.md). Deterministic."""
import math
import os
import re
import struct

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CORPUS = os.path.join(ROOT, "tests", "fuzz", "corpus")


def write(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def crc8(data):
    crc = 0xFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1D) & 0xFF if crc & 0x80 else (crc << 1) & 0xFF
    return crc ^ 0xFF


def frame(fid, payload6, status, counter):
    d = bytearray(payload6[:6].ljust(6, b"\0"))
    d.append(((status & 0xF) << 4) | (counter & 0xF))
    d.append(crc8(bytes([fid & 0xFF, (fid >> 8) & 0xFF]) + bytes(d)))
    return bytes(d)


def i16(*vals):
    return b"".join(struct.pack("<h", max(-32768, min(32767, int(round(v))))) for v in vals)


# ---------------------------------------------------------------- candump
src = open(os.path.join(ROOT, "tests/tools/canlog/test_candump_log.cpp")).read()
lines = sorted(set(re.findall(r'"(\([0-9.]*\)[^"\\]*)', src)))
write("fuzz_candump", "test-lines.log", "\n".join(lines) + "\n")
write("fuzz_candump", "classic.log", "(1700000000.123456) vcan0 123#1122334455667788\n")
write("fuzz_candump", "fd.log", "(0000000001.000000) can1 12345678##3" + "AB" * 64 + "\n")
write("fuzz_candump", "remote-error.log",
      "# comment\n\n(0000000001.000000) vcan0 123#R5\n(0000000002.000000) vcan0 20000004#0004000000000000\n")
write("fuzz_candump", "dots.log", "(9999999999999.999999) vcan0 7ff#de.ad.Be.eF\r\n")

# ---------------------------------------------------------------- ASC and the record iterator
# The first byte chooses the header (0: none, the text as it is; 1..4: base
# hex/dec, timestamps absolute/relative), see fuzz_asc.cpp.
ASC_ABS = ("date Tue Nov 14 22:13:20 2023\nbase hex  timestamps absolute\nno internal events logged\n"
           "   0.000000 1  100             Rx   d 8 11 22 33 44 55 66 77 88\n"
           "   0.010000 1  101             Tx   d 2 01 02\n"
           "   0.020000 1  12345678x       Rx   r 0\n")
ASC_REL = ("Begin Triggerblock Tue Nov 14 10:13:20.1 PM 2023\n"
           " 0.000000 Start of measurement\n"
           " 0.000000 1  256             Rx   d 8 17 34 51 68 85 102 119 136 Length = 0 BitCount = 0\n"
           " 0.005000 1  Statistic: D 0 R 0 XD 0 XR 0 E 0 O 0 B 0.00%\n"
           " 0.005000 1  257             Rx   d 2 1 2\n"
           " 0.010000 2  ErrorFrame\n"
           " 0.000000 CANFD   1 Rx        300                                   0 0 8  8 11 22 33 44 55 66 77 88\n"
           " 0.000000 1  305419896x      Rx   r\n"
           "End TriggerBlock\n")
write("fuzz_asc", "log2asc-hex-absolute.asc", b"\x00" + ASC_ABS.encode())
write("fuzz_asc", "python-can-dec-relative.asc", b"\x04" + ASC_REL.encode())
write("fuzz_asc", "frames-hex-absolute.asc", b"\x01" + "\n".join(ASC_ABS.split("\n")[3:]).encode())
write("fuzz_asc", "candump.log", b"\x00(1700000000.100000) vcan0 100#1122334455667788 R\n"
      b"(1700000000.110000) vcan0 101#0102 T\r\n\n# c\n(1700000000.120000) vcan0 12345678#R")
write("fuzz_asc", "two-interfaces.log", b"\x00(1.000000) vcan0 100#11\n(1.000001) vcan1 100#22\n")
write("fuzz_asc", "blf.blf", b"\x00LOGG\x90\x00\x00\x00" + bytes(40))

# ---------------------------------------------------------------- DBC
dbc = open(os.path.join(ROOT, "config/can/betamu.dbc")).read()
write("fuzz_dbc", "betamu.dbc", dbc)
write("fuzz_dbc", "small.dbc",
      'VERSION ""\nNS_ :\n\tNS_DESC_\nBS_:\nBU_: A B\nBO_ 256 M: 8 A\n SG_ S : 0|16@1- (0.01,0) [-327.68|327.67] "m" B\n'
      ' SG_ T m1 : 63|8@0+ (1,0) [0|255] "" B\nCM_ SG_ 256 S "c";\nVAL_ 256 T 0 "off" 1 "on" ;\n'
      'BA_DEF_ "x" INT 0 1;\nBO_ 2147483903 E: 64 B\n')

# ---------------------------------------------------------------- config
veh = open(os.path.join(ROOT, "config/vehicles/compact-4wm-ev.toml"), "rb").read()
write("fuzz_config", "compact-4wm-ev.toml", veh)
write("fuzz_config", "minimal.toml",
      '[vehicle]\nname = "m"\nmass = 1400\nyaw_inertia = 1900\n[observer]\nmodel = "linear"\n')
# Debian's toml++ 3.3.0 internal faults (docs/fuzzing.md): the loader refuses
# them before toml++ sees them.
write("fuzz_config", "toml-fault-nul.toml", b"\x5b\x00")
write("fuzz_config", "toml-fault-u038a.toml", b"\xce\x8a")
write("fuzz_config", "utf8-in-strings.toml",
      '# Kompaktfahrzeug \u00b5 \u03b2\n[vehicle]\nname = "\u00e9v"\n"k\u00e9y" = 1\n'
      "x = '''\u03bc'''\ny = \"\"\"\u03b2\"\"\"\"\n".encode())
write("fuzz_config", "ml-string-backslash.toml", b'a = """x\\\n   \xce\x8a"""\n')
write("fuzz_config", "overlong.toml", b'# \xc0\xaf\n')
write("fuzz_config", "surrogate.toml", b'a = "\xed\xa0\x80"\n')
write("fuzz_config", "truncated.toml", b'a = "\xe2\x82')

# ---------------------------------------------------------------- protocol
ids = [0x100, 0x101, 0x110, 0x111, 0x120, 0x121, 0x130]
rec = bytearray()
for k in range(40):
    sel = k % 7
    fid = ids[sel]
    payload = i16(1000 * math.sin(k), -2000 + 100 * k, 30000)
    d = frame(fid, payload, 0x7, k // 7 + 1)
    rec += bytes([sel | 0x08, 0]) + d + struct.pack("<H", 1428)
write("fuzz_protocol", "all-inputs.bin", bytes(rec))
rec = bytearray()
for k in range(20):  # bad DLC, bad CRC, repeated counter, gap, time going back
    rec += bytes([0x80 | 0x08 | (k % 7), 5 if k % 3 == 0 else (0x80 if k % 4 == 0 else 0)])
    rec += frame(ids[k % 7], i16(-32768, 32767, 0), 0xF, 3) + struct.pack("<H", 60000 if k % 5 == 0 else 10000)
write("fuzz_protocol", "faults.bin", bytes(rec))
write("fuzz_protocol", "raw-ids.bin", bytes([0x07, 0, 0x00, 0x02, 1, 2, 3, 4, 5, 6, 0x10, 0x27,
                                             0x17, 0, 0xFF, 0x1F, 1, 2, 3, 4, 5, 6, 0x10, 0x27,
                                             0x6F, 0, 0x00, 0x01, 0, 0, 0, 0, 0, 0, 0x10, 0x27]))

# ---------------------------------------------------------------- estimator
def est_step(yaw, ay, ax, delta, w, cur, gs, valid=0x1FFF):
    return struct.pack("<13fH", yaw, ay, ax, delta, *w, *cur, gs, valid)

r = 0.3  # close to the shipped vehicle's wheel radius; exactness is not needed
straight = b"".join(est_step(0, 0, 0, 0, [20 / r] * 4, [10] * 4, 20) for _ in range(60))
write("fuzz_estimator", "straight.bin", b"\x00" + straight)
write("fuzz_estimator", "straight-linear-ground.bin", b"\x03" + straight)
corner = b"".join(est_step(0.3, 6.0, 0.5, 0.05 * min(1, k / 20), [20 / r] * 4, [30] * 4, 20) for k in range(80))
write("fuzz_estimator", "corner.bin", b"\x00" + corner)
nan = struct.unpack("<f", b"\x00\x00\xc0\x7f")[0]
bad = b"".join(est_step(nan if k % 2 else math.inf, -math.inf, 1e38, -1e-45, [nan, 1e30, -20 / r, 0],
                        [math.inf, -1e6, 0, 5], -math.inf, 0x1FFF if k % 3 else 0x0A5A) for k in range(30))
write("fuzz_estimator", "nan-inf.bin", b"\x00" + bad + straight)
write("fuzz_estimator", "accel-spike.bin", b"\x00" + straight +
      b"".join(est_step(0, 0, 32.767, 0, [20 / r] * 4, [10] * 4, 20) for _ in range(30)))
write("fuzz_estimator", "wheels-zero.bin", b"\x00" + b"".join(est_step(0, 0, 0, 0, [0] * 4, [0] * 4, 20) for _ in range(5)) + straight)

# ---------------------------------------------------------------- control task
def task_frame(sel, payload6, status, fix_crc=True, fix_counter=True, before_us=8000):
    op = sel | (0x08 if fix_crc else 0) | (0x10 if fix_counter else 0)
    d = bytearray(payload6[:6].ljust(6, b"\0")) + bytes([(status & 0xF) << 4, 0])
    return bytes([op]) + bytes(d) + struct.pack("<H", before_us)


def task_tick(step_us=10000):
    return bytes([0x80 | ((step_us >> 16) & 0x3F)]) + struct.pack("<H", step_us & 0xFFFF)


def task_period(speed=20.0, yaw=0.0, ay=0.0, ax=0.0, steer=0.0, cur=10.0):
    w = speed / r
    return (task_frame(0, i16(yaw / 1e-4, ay / 1e-3, ax / 1e-3), 0x7) +
            task_frame(1, i16(steer / 1e-3, 0), 0x1) +
            task_frame(2, i16(w / 0.01, w / 0.01), 0x3) +
            task_frame(3, i16(w / 0.01, w / 0.01), 0x3) +
            task_frame(4, i16(cur / 0.02, cur / 0.02), 0x3) +
            task_frame(5, i16(cur / 0.02, cur / 0.02), 0x3) +
            task_frame(6, i16(speed / 0.01), 0x1) + task_tick())

drive = b"".join(task_period() for _ in range(100))
write("fuzz_control_task", "straight.bin", b"\x00" + drive)
write("fuzz_control_task", "straight-ground.bin", b"\x01" + drive)
write("fuzz_control_task", "corner.bin", b"\x00" + b"".join(task_period(yaw=0.3, ay=6.0, steer=0.8) for _ in range(100)))
write("fuzz_control_task", "gaps-and-jumps.bin", b"\x00" + drive[:len(drive) // 2] + task_tick(700000) +
      bytes([0xC0]) + struct.pack("<I", 3_000_000_000) + drive[:len(drive) // 4])
write("fuzz_control_task", "bad-frames.bin", b"\x00" + drive[:800] +
      b"".join(task_frame(k % 8, i16(32767, -32768, 0), 0xF, fix_crc=k % 2 == 0, fix_counter=k % 3 != 0, before_us=k * 300)
               for k in range(60)) + task_tick() + drive[:800])
write("fuzz_control_task", "accel-spike.bin", b"\x00" + drive + b"".join(task_period(ax=32.767) for _ in range(30)))
