#!/usr/bin/env python3
"""Writes the binary seed inputs of the fuzz targets whose input is not a file format
(observer, service, codec) into corpus/<target>/, in each harness's own encoding
(see the reader at the top of fuzz_<target>.c). Run from anywhere; the outputs are
committed, so this only needs running again when an encoding changes."""
import os
import re
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def write(target, name, data):
    d = os.path.join(HERE, "corpus", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(bytes(data))


# observer: flags, then per step 9 values (dt, steer, 4 wheels, yaw rate, ax,
# ay) and an "invalid" byte; a value is mode byte >= 48 and an int16 offset
# from its nominal in the harness's steps (dt 0.5 ms, steer 1 mrad, wheel
# 1 cm/s, yaw 0.5 mrad/s, ax and ay 5 mm/s^2), or mode 16..47 and a special's
# index, or mode < 16 and the raw bytes of the value.
def plausible(off):
    return [255] + list(struct.pack("<h", off))


def obs_step(dt=0, steer=0, wheel=0, yaw=0, ax=0, ay=0, invalid=0):
    s = plausible(dt) + plausible(steer)
    for _ in range(4):
        s += plausible(wheel)
    return s + plausible(yaw) + plausible(ax) + plausible(ay) + [invalid]


def observer_seeds():
    straight = [0]
    for _ in range(300):
        straight += obs_step()
    write("observer", "straight-20mps.bin", straight)
    # steady corner at 20 m/s: 0.5 rad at the wheel (ratio 15, wheelbase
    # 2.637 m): yaw rate about 0.25 rad/s, ay about 5 m/s^2
    corner = [3]  # ay gain estimated, learning on
    for i in range(400):
        k = min(i, 100) / 100.0
        corner += obs_step(steer=int(500 * k), yaw=int(500 * k), ay=int(1000 * k))
    write("observer", "corner-learning.bin", corner)
    # specials into every field, one after the other, between good steps
    odd = [0x80]
    for field in range(9):
        for special in range(29):
            step = obs_step()
            step[3 * field:3 * field + 3] = [16, special, 0]
            odd += obs_step() + step
    write("observer", "specials.bin", odd)
    # raw doubles: dt of 0, negative and huge
    raw = [0]
    for dt in (0.0, -0.01, 1e9, 5e-324, 0.01):
        raw += [0] + list(struct.pack("<d", dt)) + obs_step()[3:]
    write("observer", "dt-raw.bin", raw)


# service: a configuration byte (0 gripsim, 1 RAV4, 2 VW MQB), then frame
# records (fuzz_service.c): flags (time step mode, raw id), the step, the id,
# the length and the payload; the logs' own frames with their own spacing.
TOP = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
SHARED = os.environ.get("GRIPD_SHARED_DIR", os.path.join(TOP, "..", "shared"))


def supervised_ids(conf, dbc):
    names = re.findall(r"^\[Message (\w+)\]", open(conf).read(), re.M)
    ids = {}
    for m in re.finditer(r"^BO_ (\d+) (\w+):", open(dbc).read(), re.M):
        ids[m.group(2)] = int(m.group(1))
    return {ids[n] for n in names}


def log_frames(path, keep=None, seconds=None):
    first = None
    for line in open(path):
        m = re.match(r"\((\d+)\.(\d{6})\) \S+ ([0-9A-Fa-f]+)#([0-9A-Fa-f]*)", line)
        if not m:
            continue
        t = int(m.group(1)) * 1000000 + int(m.group(2))
        first = t if first is None else first
        if seconds is not None and t - first > seconds * 1e6:
            break
        can_id = int(m.group(3), 16)
        if keep is not None and can_id not in keep:
            continue
        yield t, can_id, len(m.group(3)) == 8, bytes.fromhex(m.group(4))


def service_records(conf_index, frames):
    out = [conf_index]
    last = None
    for t, can_id, ext, payload in frames:
        step = 0 if last is None else t - last
        last = t
        if 0 <= step < 65536:
            rec = [0, 8] + list(struct.pack("<H", step))
        elif step < 0 and -step < 65536:
            rec = [0, 8 | 2] + list(struct.pack("<H", -step))
        else:
            rec = [0, 8 | 3] + list(struct.pack("<i", max(-2**31, min(2**31 - 1, step // 1000))))
        rec += list(struct.pack("<I", can_id | (0x80000000 if ext else 0)))
        out += rec + [len(payload)] + list(payload)
    return out


def service_seeds():
    sim = supervised_ids(os.path.join(TOP, "conf", "gripd-sim.conf"), os.path.join(TOP, "dbc", "gripd.dbc"))
    write("service", "gripsim-chicane-2s.bin",
          service_records(0, log_frames(os.path.join(TOP, "tests", "replay", "chicane60-faults.log"), sim, 2.0)))
    rav4_dbc = os.path.join(SHARED, "data", "toyota_rav4_2017", "toyota_new_mc_pt_generated.dbc")
    rav4 = supervised_ids(os.path.join(TOP, "conf", "toyota-rav4.conf"), rav4_dbc)
    write("service", "rav4-real-1.5s.bin",
          service_records(1, log_frames(os.path.join(SHARED, "data", "toyota_rav4_2017",
                                                     "comma2k19_rav4_2018-08-02_seg40_can0.log"), rav4, 1.5)))
    for name in ("vw-mqb-day-gap", "vw-mqb-time-backwards"):
        recs = service_records(2, log_frames(os.path.join(SHARED, "repro", name + ".log")))
        write("service", name + ".bin", recs)
    # the timer between frames: the sim's frames, then the trigger stops
    recs = service_records(0, log_frames(os.path.join(TOP, "tests", "replay", "chicane60-faults.log"), sim, 1.0))
    write("service", "gripsim-then-timers.bin", recs + [0xF0] * 40)


# codec: a selector (0 gripd.dbc, 1 RAV4, 2 VW MQB, 3 a made-up signal), the
# signal (two bytes of index, or eight bytes describing one), two doubles and
# the payload.
def codec_seeds():
    values = [(0.0, 1.0), (-12.5, 12.5), (1e9, -1e9), (0.33, 0.34), (100.0, 250.0)]
    for sel in range(3):
        for k, (x1, x2) in enumerate(values):
            write("codec", "db%d-signal%d.bin" % (sel, 37 * k),
                  [sel] + list(struct.pack("<H", 37 * k)) + list(struct.pack("<dd", x1, x2)) + [0x5A] * 64)
    # made up: 8 bytes, length, Intel, signed, integer, start bit, factor, offset
    for length, order, signed, start in ((12, 0, 1, 7), (12, 1, 0, 4), (64, 1, 1, 0), (1, 0, 0, 63), (33, 0, 0, 20)):
        write("codec", "made-up-%d-%d.bin" % (length, order),
              [3, 7, length - 1, order, signed, 0] + list(struct.pack("<H", start)) + [2, 1]
              + list(struct.pack("<dd", -3.5, 7.25)) + [0xA5] * 8)


if __name__ == "__main__":
    observer_seeds()
    service_seeds()
    codec_seeds()
