"""Cross-check gripd's DBC codec (through dbc-dump) against cantools.

For every message of every DBC given: random raw payloads must decode to the
same physical values (exactly, or within one ulp), and random values must
encode to the same bytes. Usage: compare.py [--skip-missing] DBC_DUMP FILE.dbc... (--skip-missing:
exit 77, a ctest skip, when a file is missing); the seed
comes from GRIPD_SEED or the clock and is printed.
"""
import math
import os
import random
import re
import subprocess
import sys
import time

import cantools
from cantools.database.errors import DecodeError

_single = {}  # one-signal messages, for cantools' decoding of overlapping signals
DECODES_PER_MESSAGE = 300
ENCODES_PER_MESSAGE = 60


def same(a, b):
    if math.isnan(a) or math.isnan(b):
        return math.isnan(a) and math.isnan(b)
    return a == b or abs(a - b) <= math.ulp(b)


def can_id(msg):
    return msg.frame_id | (0x80000000 if msg.is_extended_frame else 0)


def run(dump, args, stdin=None):
    p = subprocess.run([dump] + args, input=stdin, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"dbc-dump {' '.join(args)} failed: {p.stderr}")
    return p.stdout.splitlines()


def present_signals(msg, decoded):
    """Signals a payload carries, given the multiplexers' decoded values."""
    present = set()
    changed = True
    while changed:
        changed = False
        for s in msg.signals:
            if s.name in present:
                continue
            if s.multiplexer_signal is None:
                ok = True
            else:
                p = s.multiplexer_signal
                ok = p in present and p in decoded and int(decoded[p]) in s.multiplexer_ids
            if ok:
                present.add(s.name)
                changed = True
    return present


def check_structure(dump, path, db, failures):
    """Message and signal properties as gripd parsed them, against cantools."""
    by_id = {can_id(m): m for m in db.messages}
    messages = signals = 0
    seen = set()
    for line in run(dump, [path, "info"]):
        f = line.split()
        if f[0] == "M":
            msg = by_id.get(int(f[1], 16))
            seen.add(int(f[1], 16))
            messages += 1
            cycle = None if int(f[5]) < 0 else int(f[5])
            got = (f[2], int(f[3]), cycle, f[7] == "1", int(f[9]))
            want = (msg.name, msg.length, msg.cycle_time, msg.is_fd, len(msg.signals)) if msg else None
            if got != want:
                failures.append(f"{path} message {f[1]}: gripd {got} cantools {want}")
        elif f[0] == "S":
            msg = by_id[int(f[1], 16)]
            sig = msg.get_signal_by_name(f[2])
            signals += 1
            order = "little_endian" if f[5] == "intel" else "big_endian"
            ranges = []
            if f[13] != "-":
                for r in f[13].split(","):
                    lo, hi = r.split("-")
                    ranges.extend(range(int(lo), int(hi) + 1))
            got = [int(f[3]), int(f[4]), order, f[6] == "signed", f[7] != "0",
                   float(f[8]), float(f[9]), f[12] if f[12] != "-" else None, ranges or None,
                   int(f[15]), bytes.fromhex(f[17]) if f[17] != "-" else b""]
            want = [sig.start, sig.length, sig.byte_order, sig.is_signed, sig.is_float,
                    float(sig.scale), float(sig.offset), sig.multiplexer_signal,
                    sorted(sig.multiplexer_ids) if sig.multiplexer_ids else None,
                    len(sig.choices or {}), (sig.unit or "").encode("cp1252")]
            # cantools keeps [min|max] as written, except [0|0] (no range) as None
            for k, v in ((10, sig.minimum), (11, sig.maximum)):
                if v is not None and float(f[k]) != float(v):
                    failures.append(f"{path} {msg.name}.{sig.name}: limit gripd {f[k]} cantools {v}")
            if got != want:
                failures.append(f"{path} {msg.name}.{sig.name}: gripd {got} cantools {want}")
    if seen != set(by_id):
        failures.append(f"{path}: messages gripd {sorted(seen)} cantools {sorted(by_id)}")
    return messages, signals


def compare_decoded(lines, path, db, failures, stats):
    """Compare dbc-dump's D/S/U lines with cantools' decoding of the same payloads."""
    by_id = {can_id(m): m for m in db.messages}
    for line in lines:
        f = line.split()
        if f[0] == "U":
            stats["unknown"] += 1
            if int(f[1], 16) in by_id:
                failures.append(f"{path}: gripd knows no message {f[1]}")
            continue
        msg = by_id[int(f[1], 16)]
        data = bytes.fromhex(f[2]) if f[2] != "-" else b""
        if f[0] == "S":
            # gripd refused a frame shorter than its message; cantools must too
            stats["short"] += 1
            try:
                msg.decode(data, decode_choices=False, scaling=True)
                failures.append(f"{path} {msg.name} {f[2]}: cantools decoded a short frame gripd refused")
            except DecodeError:
                pass
            continue
        assert f[0] == "D", line
        ours = {}
        for kv in f[3:]:
            name, val = kv.split("=", 1)
            ours[name] = float(val)
        stats["payloads"] += 1
        try:
            theirs = msg.decode(data, decode_choices=False, scaling=True)
        except DecodeError:
            if not msg.is_multiplexed():
                # overlapping signals (real files have them) make cantools'
                # unpacking fail: it decodes each signal on its own then
                stats["overlapped"] += 1
                theirs = {}
                for sig in msg.signals:
                    key = (msg.name, sig.name)
                    if key not in _single:
                        _single[key] = cantools.database.can.Message(
                            frame_id=msg.frame_id, name=msg.name, length=msg.length, signals=[sig],
                            is_extended_frame=msg.is_extended_frame, strict=False)
                    theirs.update(_single[key].decode(data[:msg.length], decode_choices=False,
                                                      scaling=True))
            else:
                theirs = None
        if theirs is None:
            # cantools refuses a multiplexer value that selects no signal
            # (the case of cantools #146); gripd then decodes the signals
            # whose multiplexers (at every level) select them
            stats["refused"] += 1
            expect = present_signals(msg, ours)
            if set(ours) != expect:
                failures.append(f"{path} {msg.name} {f[2]}: cantools refused the multiplexer "
                                f"value, gripd decoded {sorted(ours)}, expected {sorted(expect)}")
            continue
        if set(ours) != set(theirs):
            failures.append(f"{path} {msg.name} {f[2]}: signals differ: gripd {sorted(ours)} "
                            f"cantools {sorted(theirs)}")
            continue
        for name, b in theirs.items():
            stats["values"] += 1
            if not same(ours[name], float(b)):
                failures.append(f"{path} {msg.name}.{name} payload {f[2]}: gripd {ours[name]!r} "
                                f"cantools {b!r}")


def new_stats():
    return {"payloads": 0, "values": 0, "refused": 0, "overlapped": 0, "short": 0, "unknown": 0}


def check_decode(dump, path, db, seed, rng, failures):
    stats = new_stats()
    compare_decoded(run(dump, [path, "decode", str(DECODES_PER_MESSAGE), str(seed)]), path, db,
                    failures, stats)
    # frames shorter than their message (refused by both, opendbc #3403) and
    # longer (CAN FD padding: both decode the message's bytes)
    requests = []
    for msg in db.messages:
        for _ in range(10):
            if msg.length > 0:
                n = rng.randrange(msg.length)
                requests.append(f"{can_id(msg):X} {rng.randbytes(n).hex() or '-'}")
            n = msg.length + rng.randint(1, 8)
            requests.append(f"{can_id(msg):X} {rng.randbytes(n).hex()}")
    compare_decoded(run(dump, [path, "frames"], stdin="\n".join(requests) + "\n"), path, db,
                    failures, stats)
    if any(m.length > 0 for m in db.messages) and stats["short"] == 0:
        failures.append(f"{path}: no short frame was compared")
    return stats


CANDUMP = re.compile(r"^\(\S+\)\s+\S+\s+([0-9A-Fa-f]+)#([0-9A-Fa-f]*)\s*$")
VECTOR = re.compile(r"^\w+\s+0x([0-9A-Fa-f]+)\s+ctr=\s*\d+\s+([0-9A-Fa-f]+)\b")


def check_recording(dump, path, db, recording, failures):
    """Real frames (a candump -l log, or the VW test-vector list) decoded by both."""
    requests = []
    with open(recording) as f:
        for line in f:
            m = CANDUMP.match(line) or VECTOR.match(line)
            if m:
                requests.append(f"{m.group(1)} {m.group(2) or '-'}")
    if not requests:
        failures.append(f"{recording}: no frames found")
    stats = new_stats()
    compare_decoded(run(dump, [path, "frames"], stdin="\n".join(requests) + "\n"), path, db,
                    failures, stats)
    return len(requests), stats


def raw_range(sig):
    if sig.is_signed:
        return -(1 << (sig.length - 1)), (1 << (sig.length - 1)) - 1
    return 0, (1 << sig.length) - 1


def signal_mask(sig):
    """The frame bits sig occupies (frame bit k = byte k/8, bit k%8; for
    Motorola the start bit is the MSB, the rule of can.md)."""
    if sig.byte_order == "little_endian":
        bits = range(sig.start, sig.start + sig.length)
    else:
        msb = 8 * (sig.start // 8) + 7 - sig.start % 8
        bits = [8 * (b // 8) + 7 - b % 8 for b in range(msb, msb + sig.length)]
    mask = 0
    for k in bits:
        mask |= 1 << k
    return mask


_mux_choice = {}


def pick_included(msg, rng):
    """A consistent multiplexer path: the multiplexers' values and the signals they select."""
    for s in msg.signals:
        if s.is_multiplexer:
            ids = sorted({i for t in msg.signals if t.multiplexer_signal == s.name
                          for i in (t.multiplexer_ids or [])})
            _mux_choice[(msg.name, s.name)] = rng.choice(ids) if ids else 0
    included = []
    changed = True
    while changed:
        changed = False
        for s in msg.signals:
            if s in included:
                continue
            if s.multiplexer_signal is None:
                ok = True
            else:
                parent = msg.get_signal_by_name(s.multiplexer_signal)
                ok = parent in included and _mux_choice[(msg.name, parent.name)] in s.multiplexer_ids
            if ok:
                included.append(s)
                changed = True
    return included


def random_value(sig, rng, raw_override=None):
    """A physical value whose raw value lies in the signal's range."""
    if sig.is_float:
        if sig.length == 32:
            raw = rng.uniform(-1.0, 1.0) * 10.0 ** rng.randint(-30, 30)
        else:
            raw = rng.uniform(-1.0, 1.0) * 10.0 ** rng.randint(-300, 300)
        return float(sig.conversion.raw_to_scaled(raw, decode_choices=False))
    lo, hi = raw_range(sig)
    raw = raw_override if raw_override is not None else rng.randint(lo, hi)
    phys = float(sig.conversion.raw_to_scaled(raw, decode_choices=False))
    if raw_override is None and lo < raw < hi and rng.random() < 0.5:
        # off the grid: up to half a step either way, sometimes exactly half
        # (a tie: both sides round half to even)
        step = sig.conversion.scale
        frac = 0.5 if rng.random() < 0.2 else rng.uniform(-0.45, 0.45)
        phys = phys + frac * step
    return phys


def check_encode(dump, path, db, rng, failures):
    requests, expected = [], []
    for msg in db.messages:
        for _ in range(ENCODES_PER_MESSAGE):
            included = pick_included(msg, rng)
            # overlapping signals (real files have them) are OR-ed by cantools
            # and written in turn by gripd: only one of each overlapping group
            # gets a non-zero value, and the zero ones are written first
            used = 0
            zero, nonzero = [], []
            order = sorted(included, key=lambda s: not s.is_multiplexer)
            for s in order:
                mask = signal_mask(s)
                if s.is_multiplexer or not (mask & used):
                    nonzero.append(s)
                    used |= mask
                else:
                    zero.append(s)
            values = {}
            for s in zero:
                values[s.name] = random_value(s, rng, raw_override=0)
            for s in nonzero:
                if s.is_multiplexer:
                    values[s.name] = float(s.conversion.raw_to_scaled(
                        _mux_choice[(msg.name, s.name)], decode_choices=False))
                else:
                    values[s.name] = random_value(s, rng)
            target = msg
            if zero:
                # cantools cannot encode overlapping signals: it encodes the
                # non-overlapping ones, as a message of just those
                target = cantools.database.can.Message(
                    frame_id=msg.frame_id, name=msg.name, length=msg.length,
                    signals=nonzero, is_extended_frame=msg.is_extended_frame, strict=False)
            try:
                data = target.encode({s.name: values[s.name] for s in nonzero},
                                     scaling=True, padding=False, strict=False)
            except Exception as e:  # a tie rounded past the range: not comparable
                failures.append(f"{path} {msg.name}: cantools could not encode {values}: {e}")
                continue
            names = [s.name for s in zero] + [s.name for s in nonzero]
            requests.append(f"{can_id(msg):X} " + " ".join(f"{n}={values[n]!r}" for n in names))
            expected.append((msg, data, values))
    lines = run(dump, [path, "encode"], stdin="\n".join(requests) + "\n")
    if len(lines) != len(expected):
        failures.append(f"{path}: {len(expected)} encode requests, {len(lines)} answers")
        return 0, 0
    signals = 0
    for line, (msg, data, values) in zip(lines, expected):
        f = line.split()
        signals += len(values)
        ours = bytes.fromhex(f[2]) if f[2] != "-" else b""
        if ours != data or len(f) > 3:
            failures.append(f"{path} {msg.name} {values}: gripd {f[2:]} cantools {data.hex().upper()}")
    return len(expected), signals


def main():
    args = sys.argv[1:]
    skip_missing = False
    recordings = {}
    while args and args[0].startswith("--"):
        opt = args.pop(0)
        if opt == "--skip-missing":
            skip_missing = True
        elif opt == "--frames":
            dbc, log = args.pop(0).split("=", 1)
            recordings.setdefault(dbc, []).append(log)
        else:
            sys.exit(f"unknown option {opt}")
    dump, paths = args[0], args[1:]
    seed = int(os.environ.get("GRIPD_SEED", str(time.time_ns() % 1000000007)))
    print(f"seed {seed} (GRIPD_SEED={seed} to repeat)")
    rng = random.Random(seed)
    failures = []
    missing = [p for p in paths + [r for rs in recordings.values() for r in rs] if not os.path.exists(p)]
    if missing:
        print(f"missing files (set GRIPD_SHARED_DIR to the shared/ folder): {missing}")
        return 77 if skip_missing else 1
    for path in paths:
        name = os.path.basename(path)
        db = cantools.database.load_file(path, strict=False)
        messages, signals = check_structure(dump, path, db, failures)
        print(f"{name}: {messages} messages and {signals} signals parsed as cantools "
              f"parses them (names, id, length, cycle time, CAN FD, bit layout, sign, float type, scaling, "
              f"limits, multiplexing, value-table size, unit)")
        st = check_decode(dump, path, db, seed, rng, failures)
        print(f"{name}: decoded {st['payloads']} random payloads ({DECODES_PER_MESSAGE} per message), "
              f"{st['values']} values equal ({st['refused']} payloads with an unassigned multiplexer "
              f"value, {st['overlapped']} of messages with overlapping signals); {st['short']} frames "
              f"shorter than their message refused by both")
        frames, signals = check_encode(dump, path, db, rng, failures)
        print(f"{name}: encoded {frames} frames ({ENCODES_PER_MESSAGE} per message), "
              f"{signals} signal values, bytes equal")
        for rec in recordings.get(path, []):
            n, st = check_recording(dump, path, db, rec, failures)
            print(f"{name}: {os.path.basename(rec)}: {n} real frames, {st['payloads']} of described ids "
                  f"decoded, {st['values']} values equal, {st['short']} short frames refused by both, "
                  f"{st['unknown']} of undescribed ids")
    for f in failures[:20]:
        print("MISMATCH", f[:400])
    if failures:
        print(f"{len(failures)} mismatches")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
