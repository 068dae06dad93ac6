#!/usr/bin/env python3
"""Wrong sensors through gripd: how long VALID takes to clear and to come back.

gripsim drives a scenario with one wrong sensor (stuck, offset, scaled,
sign-flipped or drifting, `gripsim --fault`) from T0 for DUR seconds; gripd
runs the log offline (--dump-estimates: the service's status bits of every
estimate set). For each fault: which plausibility or consistency bits tripped,
the time from T0 to the first estimate set without VALID, and the time from
the fault's end to the first VALID set again.

  --table FILE   every fault of the table (docs/daemon.md), markdown to FILE
  --check        a few faults, each must clear VALID and recover within its
                 bound, and the clean run must never clear it after its first
                 second (exit 1 and FAIL otherwise)
  --rav4-*       also the real RAV4 with a wrong yaw-rate unit: the
                 consistency monitor alone must clear VALID within 0.5 s

Deterministic: gripsim's seed is fixed and gripd reads no clock.
"""
import argparse
import csv
import os
import subprocess
import sys
import tempfile

VALID = 1 << 0
# INPUT_DEGRADED (bit 2) is where a frozen input shows; IMPL_STEER (bit 9):
# the steering's sign or the yaw rate it predicts
BITS = [(1 << 2, "input-degraded"), (1 << 6, "yaw-wheels"), (1 << 7, "yaw-ay"), (1 << 8, "wheels"),
        (1 << 9, "steer"), (1 << 10, "bounds"), (1 << 11, "inconsistent")]

# signal, unit, offset, scale factor, drift rate (per s): magnitudes a real
# failure produces (an offset of a few sensor resolutions would not matter)
SIGNALS = [
    ("ESP_DYN_YAW_RATE", "deg/s", 5.0, 2.0, 1.0),
    ("ESP_DYN_AY", "m/s^2", 2.0, 2.0, 0.5),
    ("ESP_STR_SWA", "deg", 30.0, 2.0, 10.0),
    ("ESP_WS_RL", "km/h", 10.0, 1.2, 2.0),
]


def faults_for(sig, off, scale, rate, t0, dur):
    return [
        ("stuck", "stuck:%s:%g:%g" % (sig, t0, dur)),
        ("offset %+g" % off, "offset:%s:%g:%g:%g" % (sig, t0, off, dur)),
        ("scale x%g" % scale, "scale:%s:%g:%g:%g" % (sig, t0, scale, dur)),
        ("sign flip", "flip:%s:%g:%g" % (sig, t0, dur)),
        ("drift %g/s" % rate, "drift:%s:%g:%g:%g" % (sig, t0, rate, dur)),
    ]


def run(cmd):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        sys.exit("FAIL: %s exited %d: %s" % (" ".join(cmd), p.returncode, p.stderr[-2000:]))
    return p


def gripd_status(args, work, name, fault):
    if fault is None and args.clean_fault:
        fault = args.clean_fault
    log = os.path.join(work, name + ".log")
    dump = os.path.join(work, name + ".csv")
    cmd = [args.gripsim, "--scenario", args.scenario, "--seed", "1", "--log", log]
    if fault:
        cmd += ["--fault", fault]
    run(cmd)
    run([args.gripd, "--config", args.conf, "--dbc-input", args.dbc, "--dbc-output", args.dbc,
         "--input", log, "--output", os.devnull, "--dump-estimates", dump, "--quiet"])
    with open(dump) as f:
        rows = [(int(r["t_us"]), int(r["status"])) for r in csv.DictReader(f)]
    t_start = rows[0][0]
    return [((t - t_start) * 1e-6, st) for t, st in rows]


def measure(rows, t0, t1):
    """(status bits seen during the fault, time from t0 to the first set
    without VALID or None, time from t1 to the first VALID set or None)"""
    bits = 0
    clear = None
    recover = None
    for t, st in rows:
        if t0 <= t < t1:
            bits |= st
            if clear is None and not st & VALID:
                clear = t - t0
        elif t >= t1 and recover is None and st & VALID:
            recover = t - t1
    return bits, clear, recover


def valid_share(rows, t0, t1):
    n = [st & VALID for t, st in rows if t0 <= t < t1]
    return 100.0 * sum(1 for v in n if v) / len(n) if n else 0.0


def wrong_unit(args, work):
    """The RAV4 with its yaw rate read in rad/s instead of the DBC's deg/s,
    the unit check bypassed and the plausibility checks off: the consistency
    monitor alone must clear VALID within 0.5 s of the log's start."""
    conf = os.path.join(work, "rav4-wrong-unit.conf")
    text, section = [], None
    with open(args.rav4_conf) as f:
        for line in f:
            s = line.strip()
            if s.startswith("["):
                section = s
            if section == "[YawRate]" and s.startswith("Unit="):
                line = "Unit=rad/s\n"
            text.append(line)
            if s == "[DBC]":
                text.append("UnsafeSkipUnitCheck=yes\n")
    text.append("\n[Plausibility]\nEnable=no\n")
    with open(conf, "w") as f:
        f.writelines(text)
    dump = os.path.join(work, "rav4.csv")
    run([args.gripd, "--config", conf, "--dbc-input", args.rav4_dbc, "--dbc-output", args.dbc,
         "--input", args.rav4_log, "--output", os.devnull, "--dump-estimates", dump, "--quiet"])
    with open(dump) as f:
        rows = [(int(r["t_us"]), int(r["status"])) for r in csv.DictReader(f)]
    t_start = rows[0][0]
    last_valid = max(((t - t_start) * 1e-6 for t, st in rows if st & VALID), default=None)
    inconsistent = sum(1 for t, st in rows if st & (1 << 11))
    print("RAV4, yaw rate in rad/s: last VALID at %s after the start, %d of %d sets model-inconsistent"
          % (fmt(last_valid), inconsistent, len(rows)))
    if last_valid is not None and last_valid > 0.5 or inconsistent < len(rows) // 2:
        print("FAIL: the consistency monitor must clear VALID within 0.5 s and keep it clear")
        return False
    return True


def names(bits):
    n = [name for b, name in BITS if bits & b]
    return ", ".join(n) if n else "-"


def fmt(x):
    return "%.2f s" % x if x is not None else "never"


def clean_invalid(rows, after):
    return sum(1 for t, st in rows if t >= after and not st & VALID)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--gripd", required=True)
    p.add_argument("--gripsim", required=True)
    p.add_argument("--conf", required=True, help="conf/gripd-sim.conf")
    p.add_argument("--nominal", help="tests/sim/accuracy/nominal.conf, appended to --conf")
    p.add_argument("--dbc", required=True)
    p.add_argument("--scenario", default="circle")
    p.add_argument("--t0", type=float, default=30.0)
    p.add_argument("--dur", type=float, default=10.0)
    p.add_argument("--table", help="write the markdown table here")
    p.add_argument("--check", action="store_true")
    p.add_argument("--clean-fault", help="a fault in the clean run (the test's twin: must FAIL)")
    p.add_argument("--rav4-conf", help="conf/toyota-rav4.conf: also the wrong-unit run")
    p.add_argument("--rav4-dbc")
    p.add_argument("--rav4-log")
    args = p.parse_args()

    with tempfile.TemporaryDirectory(prefix="gripd-faults-") as work:
        if args.nominal:
            conf = os.path.join(work, "gripd-sim-nominal.conf")
            with open(conf, "w") as out:
                for part in (args.conf, args.nominal):
                    with open(part) as f:
                        out.write(f.read() + "\n")
            args.conf = conf
        failed = False
        if args.rav4_conf:
            failed = not wrong_unit(args, work)
        clean = gripd_status(args, work, "clean", None)
        bad = clean_invalid(clean, 1.0)
        print("clean %s: %d estimate sets without VALID after the first second" % (args.scenario, bad))
        failed = failed or bad != 0
        t0, dur = args.t0, args.dur
        if args.check:
            # bounds: the measured times on circle (docs/daemon.md) with some margin;
            # the yaw flip's recovery waits for the NIS window (200 updates) to refill
            cases = [("ESP_DYN_YAW_RATE", "sign flip", "flip:ESP_DYN_YAW_RATE:%g:%g" % (t0, dur), 0.5, 5.0),
                     ("ESP_WS_RL", "stuck", "stuck:ESP_WS_RL:%g:%g" % (t0, dur), 2.5, 2.0),
                     ("ESP_DYN_AY", "offset +2", "offset:ESP_DYN_AY:%g:2:%g" % (t0, dur), 0.5, 2.0),
                     ("ESP_DYN_AY", "drift 0.5/s", "drift:ESP_DYN_AY:%g:0.5:%g" % (t0, dur), 4.0, 3.0),
                     # the steering against the yaw rate (measured 0.69 s, 1.52 s)
                     ("ESP_STR_SWA", "offset +30", "offset:ESP_STR_SWA:%g:30:%g" % (t0, dur), 1.5, 3.0),
                     # the yaw rate against its three witnesses (measured 1.20 s, 1.07 s)
                     ("ESP_DYN_YAW_RATE", "offset +5", "offset:ESP_DYN_YAW_RATE:%g:5:%g" % (t0, dur), 2.0, 2.5),
                     # a frozen yaw rate in the circle (measured 7.61 s, 0.97 s)
                     ("ESP_DYN_YAW_RATE", "stuck", "stuck:ESP_DYN_YAW_RATE:%g:%g" % (t0, dur), 9.0, 2.0)]
        else:
            cases = [(sig, label, spec, None, None) for sig, _u, off, sc, rate in SIGNALS
                     for label, spec in faults_for(sig, off, sc, rate, t0, dur)]
        lines = ["| signal | fault | tripped | VALID cleared after | VALID during the fault | VALID back after its end |",
                 "| --- | --- | --- | --- | --- | --- |"]
        for sig, label, spec, max_clear, max_recover in cases:
            rows = gripd_status(args, work, "f", spec)
            bits, clear, recover = measure(rows, args.t0, args.t0 + args.dur)
            share = valid_share(rows, args.t0, args.t0 + args.dur)
            back = fmt(recover) if clear is not None else "-"
            if clear is not None and recover == 0.0:
                back = "already back"
            lines.append("| %s | %s | %s | %s | %.0f %% | %s |" % (sig, label, names(bits), fmt(clear), share, back))
            print("%-18s %-12s tripped %-32s clear %-8s valid %3.0f %% back %s" % (sig, label, names(bits), fmt(clear), share, back))
            if args.check and (clear is None or clear > max_clear or recover is None or
                               recover > max_recover):
                print("FAIL: %s: VALID cleared after %s (at most %g s), back after %s (at most %g s)"
                      % (spec, fmt(clear), max_clear, fmt(recover), max_recover))
                failed = True
        if args.table:
            with open(args.table, "w") as f:
                f.write("\n".join(lines) + "\n")
    if failed:
        print("faults: FAIL")
        return 1
    print("faults: PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
