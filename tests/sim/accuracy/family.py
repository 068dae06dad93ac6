#!/usr/bin/env python3
"""gripd over a random family of cars: each car drawn from the
distributions of real passenger cars below, simulated by gripsim (--params),
configured in gripd the way a user would (off by random amounts), every
scenario run cold (gripd starts with it), warm (a warm-up of ordinary
driving on the same road in the same log) and, when gripd's offline mode has
--state, warm from a state file written by a separate warm-up log.

Modes (see --help):
  report  the whole family, docs/accuracy/family.md with plots (scripts/family.sh)
  check   a small family against committed medians and 90th percentiles
          (tests/sim/accuracy/targets-family-<real>.txt); exit 1 when a figure
          got worse by more than the margin (the ctest accuracy_family)
  write   (re)write that targets file from this build

Everything is deterministic: the cars from --seed, gripsim's noise from the
car's index, and gripd reads no clock.
"""
import argparse
import csv
import math
import multiprocessing
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time

import cantools

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import evaluate as ev  # noqa: E402  (make_config, ts_us and the metric helpers)

G = 9.80665
EPOCH_US = 1767225600 * 1000000  # gripsim's log clock starts at 2026-01-01T00:00:00Z

# ---- the family: where each distribution comes from ------------------------
# "estimation.md" is ../shared/notes/estimation.md, "Typical passenger cars";
# the others are the usual ranges of vehicle-dynamics textbooks for passenger
# cars, small car to mid-size SUV (Gillespie, Fundamentals of Vehicle Dynamics;
# Pacejka, Tyre and Vehicle Dynamics), not one car's. Uniform between the
# bounds unless the text says otherwise. (key, low, high, unit, source)
DISTRIBUTIONS = [
    ("mass_kg", 1100.0, 2000.0, "kg", "estimation.md: 1100-2000 kg"),
    ("wheelbase_m", 2.45, 2.95, "m", "small car to mid-size SUV (estimation.md's L1 + L2: 2.3-2.8 m, widened for SUVs)"),
    ("front_load_share", 0.52, 0.62, "", "static load on the front axle; front-engined cars 52-62 % (the estimation.md CG ranges give 54-64 %)"),
    ("yaw_gyration_index", 0.85, 1.05, "", "Iz / (m L1 L2), the dynamic index: 0.85-1.05 for passenger cars; Iz then falls in estimation.md's 1500-4300 kg m^2"),
    ("track_m", 1.45, 1.65, "m", "estimation.md: 1.4-1.6 m, widened to 1.65 for SUVs; the rear within +-3 cm of the front"),
    ("cg_height_m", 0.48, 0.68, "m", "estimation.md: 0.5-0.6 m; 0.48-0.68 to include saloons and SUVs"),
    ("steer_ratio", 14.0, 16.0, "", "estimation.md: 14-16"),
    ("cornering_coeff_front_per_rad", 12.0, 18.0, "1/rad", "cornering stiffness over load at the static load (front): the default truth has 14.7; estimation.md's 50-70 kN/rad per tyre is 12-17 at a mid-size car's 4.1-4.3 kN, and the stiffness follows the tyre size, i.e. the load, so the family spans 36-102 kN/rad from the small car's rear to the SUV's front"),
    ("rear_over_front_coeff", 1.05, 1.35, "", "rear cornering coefficient over the front's: understeering cars (rear tyres less loaded, same size)"),
    ("q_cz", 0.1, 0.4, "", "load sensitivity of the stiffness, C = C0 r (1 - q_cz (r - 1)): stiffness degressive in load (Pacejka)"),
    ("q_mu", 0.05, 0.15, "", "load sensitivity of the peak friction (Pacejka: a few % per 10 % load)"),
    ("mf_c", 1.2, 1.6, "", "Magic Formula shape C of lateral passenger-car tyres (estimation.md: C ~ 1.3; Pacejka's car tyres 1.2-1.6)"),
    ("mf_e", -1.0, 0.5, "", "Magic Formula curvature E (estimation.md: -1..0.5)"),
    ("relax_len_m", 0.3, 0.6, "m", "estimation.md: 0.3-0.6 m"),
    ("roll_gradient_deg_per_g", 3.0, 7.0, "deg/g", "passenger cars 3-6 deg/g, SUVs up to 7 (Gillespie)"),
    ("roll_freq_hz", 1.2, 2.0, "Hz", "body roll mode of passenger cars 1.2-2 Hz"),
    ("roll_damping", 0.4, 0.8, "", "roll damping ratio 0.4-0.8"),
    ("roll_front_share", 0.5, 0.65, "", "front share of the roll stiffness (understeering set-up)"),
    ("brake_front_share", 0.6, 0.75, "", "front share of the brake force"),
    ("pitch_gradient_deg_per_g", 1.0, 2.5, "deg/g", "pitch (dive) gradient"),
]
# The user's configuration is off by a uniform random amount up to these;
# wheelbase, track, steering ratio and drive are known exactly
# (spec sheet), the CG position within +-3 cm (not a physical parameter of
# the family's list: kept small).
USER_ERRORS = [
    ("CorneringStiffnessFront", 0.15, "each axle independently, of the effective value"),
    ("CorneringStiffnessRear", 0.15, ""),
    ("Mass", 0.10, ""),
    ("YawInertia", 0.10, ""),
    ("CGHeight", 0.10, ""),
    ("RelaxationLength", 0.25, ""),
    ("RollGradient", 0.20, ""),
]
CG_POS_ERR_M = 0.03
SHARE_ERR = 0.05          # brake and roll front shares: +-0.05 absolute
# Sensor zero offsets of a real ESP, uniform in +-these.
SENSOR_OFFSETS = [("yaw_rate_offset_degps", 0.5), ("swa_offset_deg", 2.0), ("ay_offset_mps2", 0.2)]
WARMUP_S = (60.0, 120.0)  # warm-up length, uniform, whole seconds

# name, gripsim scenario, road mu (None: the scenario's), glitch at (s into the scenario)
SCENARIOS = [
    ("ordinary-dry", "ordinary", None, None),
    ("ordinary-wet", "ordinary", 0.6, None),
    ("ordinary-snow", "ordinary", 0.3, None),
    ("chicane60", "chicane60", None, None),
    ("slalom-wet", "slalom-wet", None, None),
    ("sine-snow", "sine-snow", None, None),
    ("mu-step", "mu-step", None, None),
    ("brake-corner", "brake-corner", None, None),
    ("straight-brake", "straight-brake", None, None),
    ("chicane60-glitch", "chicane60", None, 6.0),
]
SCENARIO_NAMES = [s[0] for s in SCENARIOS]
GLITCH_SIGNAL = "ESP_STR_SWA"   # a tenth of its raw range off (gripsim's default): 655 deg
MU_MIN_AFTER_S = 5.0            # "the minimum mu after the first few seconds"
OBS_WRONG = 0.15                # "observable while more than 0.15 off"

# metric: (label, unit, better) -- better "low" or "high"
METRICS = [
    ("mu_rmse_exc", "μ RMSE from the excitation", "", "low"),
    ("step_held", "after the μ step: within 0.1 for good after", "s", "low"),
    ("mu_band", "truth inside μ ± 2σ (after 1 s)", "%", "high"),
    ("beta_rmse", "β RMSE after 1 s", "deg", "low"),
    ("beta_max", "β max error", "deg", "low"),
    ("fyf_rmse", "Fy RMSE front after 1 s", "N", "low"),
    ("fyr_rmse", "Fy RMSE rear after 1 s", "N", "low"),
    ("obs_wrong", "“observable” while |μ − truth| > 0.15", "%", "low"),
    ("mu_min", "minimum μ after 5 s", "", "high"),
    ("glitch_jump", "μ moved by the glitch (against the run without it, 2 s), over μ's σ", "σ", "low"),
    ("c_front_err", "learned front stiffness vs effective", "%", "low"),
    ("c_rear_err", "learned rear stiffness vs effective", "%", "low"),
    ("yaw_zero_err", "learned yaw-rate zero vs truth", "deg/s", "low"),
    ("steer_zero_err", "learned steering zero vs truth", "deg", "low"),
    ("ay_zero_err", "learned ay zero vs truth", "m/s²", "low"),
]
METRIC = {m[0]: m for m in METRICS}
PCT = {"mu_band", "obs_wrong", "c_front_err", "c_rear_err"}
# learned parameters: state-file keys and estimate-frame signals that carry them
LEARN_KEYS = {
    "c_front": (["c_front"], ["GRIPD_FR_C_FRONT", "GRIPD_LEARN_C_FRONT"]),
    "c_rear": (["c_rear"], ["GRIPD_FR_C_REAR", "GRIPD_LEARN_C_REAR"]),
    "yaw_zero": (["yaw_zero_rps", "yaw_zero"], ["GRIPD_LRN_YAW_ZERO", "GRIPD_LEARN_YAW_ZERO"]),
    "steer_zero": (["steer_zero_rad", "steer_zero", "swa_zero_rad"],
                   ["GRIPD_LRN_STEER_ZERO", "GRIPD_LEARN_STEER_ZERO"]),
    "ay_zero": (["ay_zero_mps2", "ay_zero"], ["GRIPD_LRN_AY_ZERO", "GRIPD_LEARN_AY_ZERO"]),
}


# ---- drawing a car -----------------------------------------------------------

def draw_car(seed, index):
    """One car: {"truth": {...}, "user": {...}, "sensors": {...}, "warmup_s": W}."""
    rng = random.Random("gripd-family-%d-%d" % (seed, index))
    d = {k: rng.uniform(lo, hi) for k, lo, hi, _, _ in DISTRIBUTIONS}
    m = d["mass_kg"]
    L = d["wheelbase_m"]
    l2 = d["front_load_share"] * L          # CG to rear axle
    l1 = L - l2
    iz = d["yaw_gyration_index"] * m * l1 * l2
    tf = d["track_m"]
    tr = tf + rng.uniform(-0.03, 0.03)
    fz_f = m * G * l2 / L / 2               # static load per tyre
    fz_r = m * G * l1 / L / 2
    c_f = d["cornering_coeff_front_per_rad"] * fz_f
    c_r = d["cornering_coeff_front_per_rad"] * d["rear_over_front_coeff"] * fz_r
    fz0 = 4000.0
    qcz = d["q_cz"]

    def c0(c_static, fz):
        r = fz / fz0
        return c_static / (r * (1 - qcz * (r - 1)))
    t = {
        "vehicle": {"mass_kg": m, "yaw_inertia_kgm2": iz, "cg_to_front_m": l1, "cg_to_rear_m": l2,
                    "track_front_m": tf, "track_rear_m": tr, "cg_height_m": d["cg_height_m"],
                    "steer_ratio": d["steer_ratio"]},
        "suspension": {"roll_gradient_deg_per_g": d["roll_gradient_deg_per_g"],
                       "roll_freq_hz": d["roll_freq_hz"], "roll_damping": d["roll_damping"],
                       "roll_front_share": d["roll_front_share"],
                       "pitch_gradient_deg_per_g": d["pitch_gradient_deg_per_g"]},
        "driveline": {"brake_front_share": d["brake_front_share"]},
    }
    for sec, c_static, fz in (("tyre_front", c_f, fz_f), ("tyre_rear", c_r, fz_r)):
        t[sec] = {"c_alpha0_n_per_rad": c0(c_static, fz), "fz0_n": fz0, "q_cz": qcz,
                  "q_mu": d["q_mu"], "c_shape": d["mf_c"], "e_curv": d["mf_e"],
                  "relax_len_m": d["relax_len_m"]}
    sensors = {k: rng.uniform(-a, a) for k, a in SENSOR_OFFSETS}
    t["sensors"] = dict(sensors)
    err = {k: rng.uniform(-a, a) for k, a, _ in USER_ERRORS}
    # drawn in this order, so that every car stays the same
    d_l1 = rng.uniform(-CG_POS_ERR_M, CG_POS_ERR_M)
    d_brake = rng.uniform(-SHARE_ERR, SHARE_ERR)
    d_roll = rng.uniform(-SHARE_ERR, SHARE_ERR)

    def config(err, d_l1, d_brake, d_roll):
        c = {
            "Vehicle.Mass": "%.1f" % (m * (1 + err["Mass"])),
            "Vehicle.YawInertia": "%.1f" % (iz * (1 + err["YawInertia"])),
            "Vehicle.L1": "%.3f" % (l1 + d_l1),
            "Vehicle.Track": "%.3f" % ((tf + tr) / 2),
            "Vehicle.CGHeight": "%.3f" % (d["cg_height_m"] * (1 + err["CGHeight"])),
            "Vehicle.SteeringRatio": "%.3f" % d["steer_ratio"],
            "Vehicle.CorneringStiffnessFront": "%.0f" % (c_f * (1 + err["CorneringStiffnessFront"])),
            "Vehicle.CorneringStiffnessRear": "%.0f" % (c_r * (1 + err["CorneringStiffnessRear"])),
            "Vehicle.RelaxationLength": "%.3f" % (d["relax_len_m"] * (1 + err["RelaxationLength"])),
            "Vehicle.RollGradient": "%.4f" % (math.radians(d["roll_gradient_deg_per_g"])
                                              * (1 + err["RollGradient"])),
            "Vehicle.BrakeFrontShare": "%.3f" % (d["brake_front_share"] + d_brake),
            "Vehicle.RollFrontShare": "%.3f" % (d["roll_front_share"] + d_roll),
            "Vehicle.Drive": "FWD",
        }
        c["Vehicle.L2"] = "%.3f" % (L - float(c["Vehicle.L1"]))
        return c
    user = config(err, d_l1, d_brake, d_roll)
    # the configuration a user who knew the car would write (--exact): the
    # same keys without the errors; the tyre's shape and load sensitivity
    # stay at gripd's defaults as in the user's
    exact = config({k: 0.0 for k in err}, 0.0, 0.0, 0.0)
    warm = float(rng.randint(int(WARMUP_S[0]), int(WARMUP_S[1])))
    return {"index": index, "truth": t, "user": user, "exact": exact, "sensors": sensors, "warmup_s": warm,
            "c_eff_front": c_f, "c_eff_rear": c_r, "draw": d}


# The car's truth as gripsim --params reads it (gripd.conf's dialect,
# docs/sim.md): the family's own names (section, key) -> the file's.  The
# gradients are drawn in deg/g and written in rad/g as gripd.conf's
# RollGradient= (per_g below).
TRUTH_KEYS = {
    ("vehicle", "mass_kg"): ("Vehicle", "Mass"),
    ("vehicle", "yaw_inertia_kgm2"): ("Vehicle", "YawInertia"),
    ("vehicle", "cg_to_front_m"): ("Vehicle", "L1"),
    ("vehicle", "cg_to_rear_m"): ("Vehicle", "L2"),
    ("vehicle", "track_front_m"): ("Vehicle", "TrackFront"),
    ("vehicle", "track_rear_m"): ("Vehicle", "TrackRear"),
    ("vehicle", "cg_height_m"): ("Vehicle", "CGHeight"),
    ("vehicle", "steer_ratio"): ("Vehicle", "SteeringRatio"),
    ("suspension", "roll_gradient_deg_per_g"): ("Vehicle", "RollGradient"),
    ("suspension", "roll_freq_hz"): ("Vehicle", "RollFrequency"),
    ("suspension", "roll_damping"): ("Vehicle", "RollDamping"),
    ("suspension", "roll_front_share"): ("Vehicle", "RollFrontShare"),
    ("suspension", "pitch_gradient_deg_per_g"): ("Vehicle", "PitchGradient"),
    ("driveline", "brake_front_share"): ("Vehicle", "BrakeFrontShare"),
    ("sensors", "yaw_rate_offset_degps"): ("Sensors", "YawRateOffset"),
    ("sensors", "swa_offset_deg"): ("Sensors", "SteeringWheelAngleOffset"),
    ("sensors", "ay_offset_mps2"): ("Sensors", "AyOffset"),
}
for _sec, _file_sec in (("tyre_front", "TyreFront"), ("tyre_rear", "TyreRear")):
    for _k, _fk in (("c_alpha0_n_per_rad", "CorneringStiffness"), ("fz0_n", "NominalLoad"),
                    ("q_cz", "StiffnessLoadCoefficient"), ("q_mu", "GripLoadCoefficient"),
                    ("c_shape", "ShapeFactor"), ("e_curv", "CurvatureFactor"),
                    ("relax_len_m", "RelaxationLength")):
        TRUTH_KEYS[(_sec, _k)] = (_file_sec, _fk)
PER_G = {("suspension", "roll_gradient_deg_per_g"), ("suspension", "pitch_gradient_deg_per_g")}


def per_g(deg):
    """deg/g -> the rad/g text whose reading by gripsim (value / g) is the
    double deg * (pi / 180 / g), the deg/g file's own reading, where such a
    double exists (it does not for every one: then the nearest, 1 ulp off)."""
    f = float("%.10g" % deg) * (math.pi / 180.0 / G)
    v = c = f * G
    for _ in range(4):
        c = math.nextafter(c, -math.inf)
    for _ in range(9):
        if c / G == f:
            v = c
            break
        c = math.nextafter(c, math.inf)
    return repr(v)


def parse_ini(text):
    """A --params text (gripd.conf's dialect) by the family's own names;
    values that are not numbers (Drive=fwd, LoadLag=80ms) are left out."""
    back = {v: k for k, v in TRUTH_KEYS.items()}
    out, sec = {}, None
    for line in text.splitlines():
        s = line.strip()
        if s.startswith("[") and s.endswith("]"):
            sec = s[1:-1]
        elif "=" in s and not s.startswith("#") and sec:
            k, _, v = s.partition("=")
            name = back.get((sec, k.strip()))
            if name and name not in PER_G:
                out.setdefault(name[0], {})[name[1]] = float(v)
    return out


def reference_car(defaults_text):
    """gripsim's own car (sim/truth.ini) with tests/sim/accuracy/nominal.conf: the
    single car of docs/accuracy/report.md, for comparison."""
    t = parse_ini(defaults_text)
    v = t["vehicle"]
    L = v["cg_to_front_m"] + v["cg_to_rear_m"]
    fz_f = v["mass_kg"] * G * v["cg_to_rear_m"] / L / 2
    fz_r = v["mass_kg"] * G * v["cg_to_front_m"] / L / 2
    s = t["sensors"]
    return {"index": -1, "truth": None, "user": {"Vehicle.CorneringStiffnessFront": "58500",
                                                "Vehicle.CorneringStiffnessRear": "53000"},
            "sensors": {k: s[k] for k, _ in SENSOR_OFFSETS}, "warmup_s": 90.0,
            "c_eff_front": effective_stiffness(t["tyre_front"], fz_f),
            "c_eff_rear": effective_stiffness(t["tyre_rear"], fz_r), "draw": {}}


def effective_stiffness(tyre, fz):
    """The truth's effective cornering stiffness of one tyre: the Magic
    Formula's slope at zero slip at the static load fz, load sensitivity
    included: C0 r (1 - q_cz (r - 1)), r = fz / fz0 (docs/sim.md). gripd's
    CorneringStiffnessFront/Rear are per tyre at the static load too."""
    r = fz / tyre["fz0_n"]
    return tyre["c_alpha0_n_per_rad"] * r * (1 - tyre["q_cz"] * (r - 1))


def write_truth(defaults_text, car, path):
    """gripsim --print-params with the car's values put in."""
    sec = None
    out = []
    put = {}
    for s_, keys in car["truth"].items():
        for k, x in keys.items():
            if (s_, k) not in TRUTH_KEYS:
                sys.exit("family: no --params key for %s %s" % (s_, k))
            put[TRUTH_KEYS[(s_, k)]] = per_g(x) if (s_, k) in PER_G else "%.10g" % x
    seen = set()
    for line in defaults_text.splitlines():
        s = line.strip()
        if s.startswith("[") and s.endswith("]"):
            sec = s[1:-1]
        elif "=" in s and not s.startswith("#"):
            k = s.split("=")[0].strip()
            if (sec, k) in put:
                line = "%s=%s" % (k, put[(sec, k)])
                seen.add((sec, k))
        out.append(line)
    missing = [key for key in put if key not in seen]
    if missing:
        sys.exit("family: gripsim --print-params has no %s" % missing)
    with open(path, "w") as f:
        f.write("# gripd family car %d (tests/sim/accuracy/family.py)\n" % car["index"])
        f.write("\n".join(out) + "\n")


# ---- running ------------------------------------------------------------------

def run(cmd, **kw):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)
    if r.returncode != 0:
        raise RuntimeError("%s failed (%d):\n%s" % (" ".join(cmd), r.returncode, r.stderr[-2000:]))
    return r


def gripd_has_state(gripd):
    r = subprocess.run([gripd, "--help"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    return "--state" in r.stdout


def split_log(path, t_split_us, pre, post):
    with open(path) as f, open(pre, "w") as a, open(post, "w") as b:
        for line in f:
            if line.startswith("("):
                t = ev.ts_us(line[1:line.index(")")])
                (a if t < t_split_us else b).write(line)


class Decoder:
    """Estimate frames by time stamp, from t_from_us on; the learned
    parameters of the last frame before it."""

    def __init__(self, dbc_path):
        self.db = cantools.database.load_file(dbc_path)
        self.learn_sig = {}
        names = {s.name: (m.frame_id, s) for m in self.db.messages for s in m.signals}
        for p, (_, sigs) in LEARN_KEYS.items():
            for s in sigs:
                if s in names:
                    self.learn_sig[p] = s
                    break
        for n in names:  # GRIPD_LEARN_* signals not known by name above
            if n.startswith("GRIPD_LEARN") and n not in self.learn_sig.values():
                self.learn_sig[n.lower()] = n
        self.learn_ids = {names[s][0] for s in self.learn_sig.values()}

    def decode(self, out, t_from_us):
        frames = {}
        before = {}
        with open(out) as f:
            for line in f:
                if not line.startswith("("):
                    continue
                parts = line.split()
                t = ev.ts_us(parts[0][1:-1])
                fid, _, data = parts[2].partition("#")
                fid = int(fid, 16)
                if t < t_from_us:
                    if fid in self.learn_ids:
                        before[fid] = data
                    continue
                try:
                    sig = self.db.decode_message(fid, bytes.fromhex(data), decode_choices=False)
                except (KeyError, ValueError):
                    continue
                frames.setdefault(t, {}).update(sig)
        learned = {}
        vals = {}
        for fid, data in before.items():
            vals.update(self.db.decode_message(fid, bytes.fromhex(data), decode_choices=False))
        for p, s in self.learn_sig.items():
            if s in vals:
                learned[p] = float(vals[s])
        return frames, learned


def align(frames, truth_csv, t0_s):
    """evaluate.py's series, from t0_s on, with t counted from t0_s."""
    d = {k: [] for k in ["t", "ay", "valid", "obs"]}
    for q in ev.QUANTS:
        for s in ("_true", "_est", "_sd"):
            d[q + s] = []
    with open(truth_csv) as f:
        for row in csv.DictReader(f):
            ts = float(row["t_s"])
            if ts < t0_s - 1e-9:
                continue
            fr = frames.get(ev.ts_us(row["time"]))
            if fr is None or "GRIPD_SS_BETA" not in fr or "GRIPD_FY_11" not in fr \
                    or "GRIPD_FYSD_11" not in fr:
                continue
            d["t"].append(ts - t0_s)
            d["ay"].append(float(row["ay_mps2"]))
            d["valid"].append(int(fr["GRIPD_SS_VALID"]))
            d["obs"].append(int(fr["GRIPD_SS_MU_OBSERVABLE"]))
            d["beta_true"].append(math.degrees(float(row["beta_rad"])))
            d["beta_est"].append(float(fr["GRIPD_SS_BETA"]))
            d["beta_sd"].append(float(fr["GRIPD_SS_BETA_SD"]))
            for w in ev.WHEELS:
                d["fy%s_true" % w].append(float(row["fy%s_n" % w]))
                d["fy%s_est" % w].append(float(fr["GRIPD_FY_" + w]))
                d["fy%s_sd" % w].append(float(fr["GRIPD_FYSD_" + w]))
            d["mu_true"].append(float(row["mu"]))
            d["mu_est"].append(float(fr["GRIPD_SS_MU"]))
            d["mu_sd"].append(float(fr["GRIPD_SS_MU_SD"]))
    return d


GLITCH_WINDOW_S = 2.0


def run_metrics(d, scenario, glitch_s, clean=None):
    m = {}
    if not d["t"]:
        return {"missing": 1}
    tex = ev.excitation_start(d)
    m["mu_rmse_exc"] = ev.rmse_max(d, "mu", tex)[0] if tex is not None else None
    m["mu_band"] = ev.band_share(d, "mu", ev.SKIP_S)
    m["beta_rmse"] = ev.rmse_max(d, "beta", ev.SKIP_S)[0]
    m["beta_max"] = ev.rmse_max(d, "beta")[1]
    for ax, ws in (("fyf", ("11", "12")), ("fyr", ("21", "22"))):
        r = [ev.rmse_max(d, "fy" + w, ev.SKIP_S)[0] for w in ws]
        m[ax + "_rmse"] = math.sqrt(sum(x * x for x in r) / len(r))
    n = len(d["t"])
    m["obs_wrong"] = sum(1 for o, e, t in zip(d["obs"], d["mu_est"], d["mu_true"])
                         if o and abs(e - t) > OBS_WRONG) / n
    after = [e for t, e in zip(d["t"], d["mu_est"]) if t >= MU_MIN_AFTER_S]
    m["mu_min"] = min(after) if after else None
    if scenario == "mu-step":
        ts = ev.mu_step_time(d)
        if ts is not None:
            held = ev.mu_times(d, ts)[1]
            m["step_held"] = held if held is not None else math.inf
    if glitch_s is not None:
        # against the same run without the glitch (same car, seed and mode):
        # what the one bad frame changed, in units of mu's sd before it
        i0 = next(i for i, t in enumerate(d["t"]) if t >= glitch_s)
        sd = d["mu_sd"][i0 - 1]
        if clean is not None:
            ref = dict(zip((round(t, 3) for t in clean["t"]), clean["mu_est"]))
            diffs = [abs(e - ref[round(t, 3)]) for t, e in zip(d["t"][i0:], d["mu_est"][i0:])
                     if t <= glitch_s + GLITCH_WINDOW_S and round(t, 3) in ref]
        else:
            base = d["mu_est"][i0 - 1]
            diffs = [abs(e - base) for t, e in zip(d["t"][i0:], d["mu_est"][i0:])
                     if t <= glitch_s + GLITCH_WINDOW_S]
        m["glitch_jump"] = max(diffs) / max(sd, 1e-3) if diffs else None
    return m


def learned_errors(car, learned, user):
    """Learned vs truth: stiffness relative to the effective value (%),
    offsets in the signal's unit."""
    e = {}
    for axle, key in (("front", "c_front"), ("rear", "c_rear")):
        if key in learned:
            v = learned[key]
            conf = float(user["Vehicle.CorneringStiffness" + axle.capitalize()])
            c = v * conf if v < 10 else v     # a scale of the configured value, or N/rad
            e[key + "_err"] = abs(c / car["c_eff_" + axle] - 1)
    s = car["sensors"]
    if "yaw_zero" in learned:
        e["yaw_zero_err"] = abs(learned["yaw_zero"] - s["yaw_rate_offset_degps"])
    if "steer_zero" in learned:
        e["steer_zero_err"] = abs(learned["steer_zero"] - s["swa_offset_deg"])
    if "ay_zero" in learned:
        e["ay_zero_err"] = abs(learned["ay_zero"] - s["ay_offset_mps2"])
    return e


def read_state(path):
    """The state file's key = value [sd evidence] lines, converted to the
    units of the frames (deg/s, deg, m/s^2; stiffness as written)."""
    out = {}
    if not os.path.exists(path):
        return out
    with open(path) as f:
        for line in f:
            k, sep, v = line.partition("=")
            if not sep:
                continue
            k = k.strip()
            try:
                val = float(v.split()[0])
            except (ValueError, IndexError):
                continue
            for p, (keys, _) in LEARN_KEYS.items():
                if k in keys:
                    if k.endswith("_rps"):
                        val = math.degrees(val)
                    elif k.endswith("_rad"):
                        val = math.degrees(val)
                    out[p] = val
    return out


def gripd_run(opts, conf, log, out, state=None):
    cmd = [opts.gripd, "--config", conf, "--dbc-input", opts.dbc, "--dbc-output", opts.dbc,
           "--input", log, "--output", out, "--quiet"]
    if state:
        cmd += ["--state", state]
    run(cmd)


def run_car(job):
    """Every scenario and mode of one car: a list of result rows."""
    opts, car = job
    work = os.path.join(opts.work, "car%02d" % car["index"] if car["index"] >= 0 else "reference")
    os.makedirs(work, exist_ok=True)
    params = os.path.join(work, "truth.ini")
    if car["truth"] is None:
        with open(params, "w") as f:
            f.write(opts.defaults_text)
    else:
        write_truth(opts.defaults_text, car, params)
    conf = os.path.join(work, "gripd.conf")
    user = dict(car["exact"] if opts.exact and car.get("exact") else car["user"])
    for kv in opts.scale:
        k, _, f = kv.partition("=")
        user[k] = "%.6g" % (float(user[k]) * float(f))
    for kv in opts.set:
        k, _, v = kv.partition("=")
        user[k] = v
    ev.make_config(opts.base_conf, opts.nominal, user, conf)
    dec = Decoder(opts.dbc)
    seed = str(car["index"] + 1)
    W = car["warmup_s"]
    rows = []
    clean = {}  # chicane60's series per mode, for the glitch's effect
    for name, sc, mu, glitch in [s for s in SCENARIOS if s[0] in opts.scenarios]:
        base = [opts.gripsim, "--scenario", sc, "--seed", seed, "--params", params]
        if mu is not None:
            base += ["--mu", "%g" % mu]
        for mode in opts.modes:
            tag = os.path.join(work, "%s-%s" % (name, mode))
            t0 = 0.0 if mode == "cold" else W
            cmd = list(base)
            if mode != "cold":
                cmd += ["--warmup", "%g" % W]
            if glitch is not None:
                cmd += ["--fault", "glitch:%s:%g" % (GLITCH_SIGNAL, t0 + glitch)]
            run(cmd + ["--log", tag + ".log", "--truth", tag + ".csv"])
            learned = {}
            if mode == "warm-state":
                state = tag + ".state"
                if os.path.exists(state):
                    os.remove(state)
                split_log(tag + ".log", EPOCH_US + int(round(W * 1e6)), tag + ".pre.log",
                          tag + ".post.log")
                gripd_run(opts, conf, tag + ".pre.log", tag + ".pre.out", state)
                learned = read_state(state)
                gripd_run(opts, conf, tag + ".post.log", tag + ".out", state)
                frames, _ = dec.decode(tag + ".out", EPOCH_US + int(round(t0 * 1e6)))
            else:
                gripd_run(opts, conf, tag + ".log", tag + ".out")
                frames, learned = dec.decode(tag + ".out", EPOCH_US + int(round(t0 * 1e6)))
            d = align(frames, tag + ".csv", t0)
            if name == "chicane60":
                clean[mode] = d
            m = run_metrics(d, name, glitch, clean.get(mode) if sc == "chicane60" else None)
            if mode != "cold":
                m.update(learned_errors(car, learned, user))
            m.update({"car": car["index"], "scenario": name, "mode": mode})
            rows.append(m)
            if not opts.keep:
                for ext in (".log", ".out", ".pre.log", ".post.log", ".pre.out"):
                    if os.path.exists(tag + ext):
                        os.remove(tag + ext)
    return rows


# ---- statistics -----------------------------------------------------------------

def percentile(xs, p):
    xs = sorted(xs)
    if not xs:
        return None
    k = (len(xs) - 1) * p
    i = int(math.floor(k))
    j = min(i + 1, len(xs) - 1)
    a, b = xs[i], xs[j]
    if math.isinf(a) or math.isinf(b):
        return a if k - i < 0.5 else b
    return a + (b - a) * (k - i)


def stats(rows, scenario, mode, key):
    """(median, p90 in the bad direction, worst, n) of a metric over the family."""
    sel = [(r[key], r["car"]) for r in rows if r["scenario"] == scenario and r["mode"] == mode
           and r.get(key) is not None and r["car"] >= 0]
    if not sel:
        return None
    xs = [x for x, _ in sel]
    if METRIC[key][3] == "low":
        w = max(sel)
        return percentile(xs, 0.5), percentile(xs, 0.9), w[0], len(xs), w[1]
    w = min(sel)
    return percentile(xs, 0.5), percentile(xs, 0.1), w[0], len(xs), w[1]


def ref_value(rows, scenario, mode, key):
    for r in rows:
        if r["car"] < 0 and r["scenario"] == scenario and r["mode"] == mode:
            return r.get(key)
    return None


def fmt(key, x):
    if x is None:
        return "–"
    if math.isinf(x):
        return "never"
    if key in PCT:
        return "%.1f %%" % (100 * x)
    unit = METRIC[key][2]
    if unit == "N":
        return "%.0f" % x
    if key in ("step_held", "glitch_jump"):
        return "%.2f" % x
    if unit == "deg":
        return "%.3f" % x
    return "%.3f" % x


# ---- the family's targets --------------------------------------------------------

def issue_targets(rows, modes):
    """[(target, figure, met)]: the family's targets."""
    out = []

    def st(sc, mode, key):
        return stats(rows, sc, mode, key)
    w = "warm" if "warm" in modes else modes[-1]
    for sc in ("chicane60", "slalom-wet", "sine-snow"):
        s = st(sc, w, "mu_rmse_exc")
        if s:
            out.append(("%s, %s: μ RMSE from the excitation ≤ 0.07 median, ≤ 0.10 p90" % (sc, w),
                        "%.3f / %.3f" % (s[0], s[1]), s[0] <= 0.07 and s[1] <= 0.10))
    s = st("mu-step", w, "step_held")
    if s:
        out.append(("mu-step, %s: within 0.1 of the new μ for good within 1 s (median)" % w,
                    fmt("step_held", s[0]) + ("" if math.isinf(s[0]) else " s"), s[0] <= 1.0))
    worst_band = None
    for sc in SCENARIO_NAMES:
        s = st(sc, w, "mu_band")
        if s and (worst_band is None or s[0] < worst_band[1]):
            worst_band = (sc, s[0])
    if worst_band:
        out.append(("%s: truth inside μ ± 2σ ≥ 90 %% of the time (median, worst scenario)" % w,
                    "%.1f %% (%s)" % (100 * worst_band[1], worst_band[0]), worst_band[1] >= 0.90))
    bm = [st(sc, w, "beta_rmse") for sc in SCENARIO_NAMES]
    bm = [(s[0], sc) for s, sc in zip(bm, SCENARIO_NAMES) if s]
    if bm:
        b = max(bm)
        out.append(("%s: β RMSE ≤ 0.08° (median, worst scenario)" % w, "%.3f° (%s)" % b, b[0] <= 0.08))
    bx = [(st(sc, w, "beta_max")[2], sc, st(sc, w, "beta_max")[4]) for sc in SCENARIO_NAMES
          if st(sc, w, "beta_max")]
    if bx:
        b = max(bx)
        n_over = sum(1 for r in rows if r["mode"] == w and r["car"] >= 0
                     and (r.get("beta_max") or 0) > 0.3)
        n_all = sum(1 for r in rows if r["mode"] == w and r["car"] >= 0 and r.get("beta_max") is not None)
        out.append(("%s: β never more than 0.3° off (every car, every scenario)" % w,
                    "worst %.3f° (%s, car %d); %d of %d runs over 0.3°" % (b + (n_over, n_all)),
                    b[0] <= 0.3))
    for key, lim, what in (("fyf_rmse", 170.0, "front"), ("fyr_rmse", 250.0, "rear")):
        fm = [(st(sc, w, key)[0], sc) for sc in SCENARIO_NAMES if st(sc, w, key)]
        if fm:
            f = max(fm)
            out.append(("%s: Fy RMSE ≤ %.0f N %s (median, worst scenario)" % (w, lim, what),
                        "%.0f N (%s)" % f, f[0] <= lim))
    res = {"c_front_err": 0.03, "c_rear_err": 0.03, "yaw_zero_err": 0.01, "steer_zero_err": 0.1,
           "ay_zero_err": 0.001}
    for key, lim in res.items():
        s = None
        for mode in ("warm", "warm-state"):
            if mode in modes:
                s = s or st("ordinary-dry", mode, key)
        what = METRIC[key][1] + (" within 3 %" if "c_" in key else " within its signal's resolution (%g %s)" % (lim, METRIC[key][2]))
        if s:
            out.append(("after the warm-up: %s (median)" % what, fmt(key, s[0]), s[0] <= lim))
        else:
            out.append(("after the warm-up: %s (median)" % what, "not reported by this gripd", False))
    for mode in modes:
        wo = [(st(sc, mode, "obs_wrong")[2], sc, st(sc, mode, "obs_wrong")[4], st(sc, mode, "obs_wrong")[1])
              for sc in SCENARIO_NAMES if st(sc, mode, "obs_wrong")]
        if wo:
            x = max(wo)
            p90 = max(wo, key=lambda y: y[3])
            p90_text = ("worst p90 %.1f %% (%s)" % (100 * p90[3], p90[1]) if p90[3] > 0
                        else "p90 0.0 % on every scenario")
            out.append(("%s, every scenario and car: “observable” while > 0.15 off ≤ 2 %% of the time" % mode,
                        "worst %.1f %% (%s, car %d); %s" % (100 * x[0], x[1], x[2], p90_text),
                        x[0] <= 0.02))
        s = st("ordinary-dry", mode, "mu_min")
        if s:
            n_low = sum(1 for r in rows if r["mode"] == mode and r["scenario"] == "ordinary-dry"
                        and r["car"] >= 0 and r.get("mu_min") is not None and r["mu_min"] < 0.7)
            out.append(("%s: ordinary dry driving never reported with μ < 0.7" % mode,
                        "lowest %.3f (car %d); %d of %d cars below 0.7" % (s[2], s[4], n_low, s[3]),
                        s[2] >= 0.7))
    return out


# ---- modes -------------------------------------------------------------------------

def run_family(opts):
    cars = [draw_car(opts.seed, i) for i in range(opts.cars)]
    jobs = [(opts, c) for c in cars]
    if opts.reference:
        jobs.insert(0, (opts, reference_car(opts.defaults_text)))
    rows = []
    if opts.workers > 1:
        with multiprocessing.Pool(opts.workers) as pool:
            for r in pool.imap_unordered(run_car, jobs):
                rows += r
    else:
        for j in jobs:
            rows += run_car(j)
    rows.sort(key=lambda r: (r["car"], SCENARIO_NAMES.index(r["scenario"]), r["mode"]))
    return cars, rows


def check_keys(scenarios):
    keys = []
    for sc in scenarios:
        for k in ("mu_rmse_exc", "mu_band", "beta_rmse", "fyf_rmse", "fyr_rmse", "obs_wrong"):
            keys.append((sc, k))
        if sc == "mu-step":
            keys.append((sc, "step_held"))
        if sc.startswith("ordinary"):
            keys.append((sc, "mu_min"))
        if sc.endswith("glitch"):
            keys.append((sc, "glitch_jump"))
    return keys


# margins: relative, and absolute in the metric's unit
MARGIN_ABS = {"mu_rmse_exc": 0.02, "mu_band": 0.05, "beta_rmse": 0.01, "fyf_rmse": 20.0,
              "fyr_rmse": 20.0, "obs_wrong": 0.02, "step_held": 0.5, "mu_min": 0.05,
              "glitch_jump": 1.0}


def mode_check(opts, write):
    cars, rows = run_family(opts)
    now = {}
    for sc, k in check_keys(opts.scenarios):
        for mode in opts.modes:
            s = stats(rows, sc, mode, k)
            if s:
                now[(sc, mode, k)] = (s[0], s[1])
    if write:
        with open(opts.targets, "w") as f:
            f.write("# gripd over a small random family (tests/sim/accuracy/family.py check): %d cars,\n"
                    "# seed %d; per scenario, mode and figure the median and the 90th percentile\n"
                    "# (10th where higher is better). Regenerate after a change of the estimator\n"
                    "# (and review the diff):\n#   scripts/family.sh --write\n"
                    % (opts.cars, opts.seed))
            for (sc, mode, k), (a, b) in now.items():
                f.write("%s %s %s %.6g %.6g\n" % (sc, mode, k, a, b))
        print("family: wrote %s" % opts.targets)
        return 0
    want = {}
    with open(opts.targets) as f:
        for line in f:
            if line.strip() and not line.startswith("#"):
                sc, mode, k, a, b = line.split()
                want[(sc, mode, k)] = (float(a), float(b))
    bad = []
    for key, (a0, b0) in want.items():
        sc, mode, k = key
        if key not in now:
            print("FAIL %s %s %s: not measured" % key)
            bad.append(key)
            continue
        a, b = now[key]
        low = METRIC[k][3] == "low"
        ok = True
        for what, x, x0 in (("median", a, a0), ("p90", b, b0)):
            if low:
                lim = x0 * (1 + opts.margin) + MARGIN_ABS[k]
                good = x <= lim
            else:
                lim = x0 * (1 - opts.margin) - MARGIN_ABS[k]
                good = x >= lim
            if math.isinf(x0):
                good = True
            print("%s %-16s %-10s %-12s %-6s %10.4g  target %10.4g  limit %10.4g" % (
                "ok  " if good else "FAIL", sc, mode, k, what, x, x0, lim))
            ok = ok and good
        if not ok:
            bad.append(key)
    if bad:
        print("family: %d figure(s) worse than %s: %s" % (
            len(bad), os.path.basename(opts.targets), " ".join("%s/%s/%s" % k for k in bad)))
        return 1
    print("family: every median and 90th percentile within the margin of %s"
          % os.path.basename(opts.targets))
    return 0


COLOURS = ["#9400d3", "#009e73", "#56b4e9", "#e69f00", "#d55e00", "#0072b2", "#000000", "#cc79a7",
           "#808080", "#f0e442"]


def gnuplot_cdf(path_png, title, xlabel, series, logx=False):
    """series: [(label, values)] or [(label, values, colour index, dashed)]
    as empirical distributions."""
    if not shutil.which("gnuplot"):
        return False
    tmp = path_png + ".dat"
    plots = []
    with open(tmp, "w") as f:
        for i, ser in enumerate(series):
            label, xs = ser[0], ser[1]
            col, dashed = (ser[2], ser[3]) if len(ser) > 2 else (i, False)
            xs = sorted(x for x in xs if x is not None and math.isfinite(x))
            for j, x in enumerate(xs):
                f.write("%g %g\n" % (x, (j + 1) / len(xs)))
            if not xs:
                f.write("nan nan\n")
            f.write("\n\n")
            plots.append("'%s' index %d with steps lw 2 lc rgb '%s' dt %d title '%s'"
                         % (tmp, i, COLOURS[col % len(COLOURS)], 2 if dashed else 1, label))
    script = ("set terminal pngcairo size 800,480 font 'sans,10'\nset output '%s'\n"
              "set title '%s'\nset xlabel '%s'\nset ylabel 'share of the cars'\n"
              "set yrange [0:1]\nset grid\nset key bottom right\n%s"
              "plot %s\n" % (path_png, title, xlabel, "set logscale x\n" if logx else "",
                             ", ".join(plots)))
    r = subprocess.run(["gnuplot"], input=script, text=True, stderr=subprocess.PIPE)
    os.remove(tmp)
    if r.returncode != 0:
        print("family: gnuplot: %s" % r.stderr)
    return r.returncode == 0


def mode_report(opts):
    t_start = time.monotonic()
    cars, rows = run_family(opts)
    minutes = (time.monotonic() - t_start) / 60
    modes = opts.modes
    L = ["# gripd over a random family of cars", "",
         "Generated by `scripts/family.sh` (tests/sim/accuracy/family.py), seed %d: %d cars drawn "
         "from the distributions below, each simulated by gripsim (`--params`, the car's "
         "truth and sensor offsets), each scenario's candump log run through `gripd --input` "
         "with the user's configuration of that car (conf/gripd-sim.conf plus a [Vehicle] "
         "section off by random amounts, as `evaluate.py`'s make_config does with nominal.conf), "
         "the estimate frames decoded with cantools and aligned with the truth. Build: %s."
         % (opts.seed, opts.cars, opts.build_note), "",
         "Modes: **cold**, gripd starts with the scenario; **warm**, the same log begins "
         "with %d–%d s of ordinary driving on the same road (gripsim `--warmup`, "
         "|ay| ≤ 35 %% of the grip) and the figures are taken from the scenario's start; "
         "**warm-state**, the warm-up is a separate log run first with `gripd --state FILE`, "
         "then the scenario with the same file." % WARMUP_S, ""]
    if opts.exact:
        L += ["**Configured exactly** (`--exact`): every car's [Vehicle] section as the car "
              "is, without the user's errors (the tyre's shape and load sensitivity, and the "
              "roll mode, still at gripd's defaults). The targets below are for the user's "
              "configuration; this run shows what its errors cost.", ""]
    if opts.state_note:
        L += [opts.state_note, ""]
    L += ["Run it: `bash scripts/family.sh` (this report: %.0f minutes with 2 workers on the "
          "shared 2-core build machine); "
          "`bash scripts/family.sh --write` regenerates the small family's targets of the ctest "
          "`accuracy_family` (8 cars, 5 scenarios; `tests/sim/accuracy/targets-family-double.txt` "
          "and `-float.txt`)." % max(1, minutes), "",
          "The figures, per run, from the scenario's start (warm: after the warm-up): μ RMSE "
          "from the first |ay| ≥ 0.5 m/s²; after the μ step (mu-step), the time from which μ "
          "stays within 0.1 of the truth to the end (“never” if it does not); the share of "
          "samples after the first second whose truth lies inside μ ± 2σ; β RMSE after the "
          "first second and β's largest error over the run; the front and rear Fy RMSE (both "
          "wheels of the axle) after the first second; the share of samples flagged “μ "
          "observable” while |μ − truth| > 0.15; the lowest μ reported after the first 5 s; "
          "for the glitch, μ's largest difference from the same run without the glitch in the "
          "2 s after the bad frame, over μ's σ before it; the learned values at the end of the warm-up (warm: the last estimate frames "
          "before the scenario; warm-state: the state file) against the truth's effective "
          "stiffness and sensor offsets.", ""]
    L += ["## The family", "",
          "| quantity | range (uniform) | unit | where it comes from |", "| --- | --- | --- | --- |"]
    for k, lo, hi, u, src in DISTRIBUTIONS:
        L.append("| %s | %g – %g | %s | %s |" % (k, lo, hi, u, src))
    L += ["", "Derived: L1, L2 from the wheelbase and the front load share; Iz = index · m · L1 · L2; "
          "the static stiffness per tyre = coefficient × static load; the Magic Formula's C0 at "
          "Fz0 = 4000 N from it and q_cz. The car's **effective cornering stiffness**, against "
          "which the user's error and the learned value are measured, is the truth tyre's slope at "
          "zero slip at the static load, load sensitivity included: C0 r (1 − q_cz (r − 1)), "
          "r = Fz,static / Fz0 (per tyre, as gripd's CorneringStiffnessFront/Rear).", "",
          "Sensor zero offsets (gripsim `[Sensors]`), uniform: yaw rate ±0.5 °/s, steering wheel "
          "±2°, ay ±0.2 m/s² (a real ESP's zero errors).", "",
          "The user's configuration, uniform errors: " + ", ".join(
              "%s ±%.0f %%" % (k, 100 * a) for k, a, _ in USER_ERRORS) +
          " (stiffness of each axle independently, of the effective value); CG position ±%.0f cm, "
          "brake and roll front shares ±%.2f; wheelbase, track, steering ratio and drive exact; "
          "the tyre shape, load sensitivity and roll mode left at gripd's defaults."
          % (100 * CG_POS_ERR_M, SHARE_ERR), ""]
    cf = [c["c_eff_front"] for c in cars]
    ms = [c["truth"]["vehicle"]["mass_kg"] for c in cars]
    L += ["Drawn: mass %.0f–%.0f kg, front stiffness %.1f–%.1f kN/rad per tyre, Magic Formula C "
          "%.2f–%.2f, E %.2f–%.2f." % (min(ms), max(ms), min(cf) / 1e3, max(cf) / 1e3,
                                      min(c["draw"]["mf_c"] for c in cars),
                                      max(c["draw"]["mf_c"] for c in cars),
                                      min(c["draw"]["mf_e"] for c in cars),
                                      max(c["draw"]["mf_e"] for c in cars)), ""]
    L += ["## The targets", "", "| target | figure | |",
          "| --- | --- | --- |"]
    for name, fig, ok in issue_targets(rows, modes):
        L.append("| %s | %s | %s |" % (name, fig, "met" if ok else "**missed**"))
    L += ["", "## Median and 90th percentile over the family", "",
          "Each cell: median / 90th percentile (for figures where higher is better, μ ± 2σ "
          "coverage and minimum μ, the 10th percentile: the worst tenth of the cars either way). "
          "Scenarios: the gripsim presets, `ordinary` on dry (1.0), wet (`--mu 0.6`) and snow "
          "(`--mu 0.3`) roads, and chicane60 with a single-sample steering-wheel glitch "
          "(`--fault glitch:ESP_STR_SWA:T`, 6 s into the scenario, a tenth of the signal's "
          "range: 655°).", ""]
    for key in [m[0] for m in METRICS]:
        unit = METRIC[key][2]
        cells = []
        any_val = False
        for sc in SCENARIO_NAMES:
            if sc not in opts.scenarios:
                continue
            c = []
            for mode in modes:
                s = stats(rows, sc, mode, key)
                c.append("–" if s is None else "%s / %s" % (fmt(key, s[0]), fmt(key, s[1])))
                any_val = any_val or s is not None
            cells.append((sc, c))
        if not any_val:
            continue
        ref = opts.reference
        L += ["### %s%s" % (METRIC[key][1], " (%s)" % unit if unit and key not in PCT else ""), "",
              "| scenario | " + " | ".join(modes) + (" | gripsim's car, nominal.conf: cold / warm |" if ref else " |"),
              "| --- |" + " --- |" * (len(modes) + (1 if ref else 0))]
        for sc, c in cells:
            if ref:
                c = c + ["%s / %s" % (fmt(key, ref_value(rows, sc, "cold", key)),
                                      fmt(key, ref_value(rows, sc, "warm", key)))]
            if any(x.replace("–", "").replace("/", "").strip() for x in c):
                L.append("| %s | %s |" % (sc, " | ".join(c)))
        L.append("")
    learned_any = any(r.get("c_front_err") is not None or r.get("yaw_zero_err") is not None
                      for r in rows)
    if not learned_any:
        L += ["No learned parameters were found: neither a state file (`--state`) nor "
              "GRIPD_LEARN/GRIPD_LRN frame signals carrying them; the learned-vs-truth rows "
              "are left out.", ""]
    # plots
    figs = []
    out = os.path.dirname(os.path.abspath(opts.report))
    sel = [s for s in ("chicane60", "slalom-wet", "sine-snow", "mu-step") if s in opts.scenarios]

    def vals(sc, mode, key):
        return [r.get(key) for r in rows if r["scenario"] == sc and r["mode"] == mode]
    if opts.plots:
        p = os.path.join(out, "family-mu-rmse.png")
        if gnuplot_cdf(p, "μ RMSE from the start of lateral excitation over the family",
                       "μ RMSE", [("%s %s" % (sc, m), vals(sc, m, "mu_rmse_exc"), i, k > 0)
                                  for i, sc in enumerate(sel) for k, m in enumerate(modes[:2])]):
            figs.append(("μ RMSE from the excitation, cold and warm", "family-mu-rmse.png"))
        p = os.path.join(out, "family-obs-wrong.png")
        if gnuplot_cdf(p, "share of the time flagged observable while more than 0.15 off",
                       "share of the run",
                       [("%s %s" % (sc, m), vals(sc, m, "obs_wrong"), i, k > 0)
                        for i, sc in enumerate(["ordinary-dry", "chicane60", "sine-snow",
                                                "brake-corner", "chicane60-glitch"])
                        if sc in opts.scenarios for k, m in enumerate(modes[:2])]):
            figs.append(("“observable” while wrong", "family-obs-wrong.png"))
        p = os.path.join(out, "family-beta-fy.png")
        if gnuplot_cdf(p, "beta RMSE after 1 s (deg), warm", "beta RMSE (deg)",
                       [(sc, vals(sc, modes[-1] if "warm" not in modes else "warm", "beta_rmse"))
                        for sc in sel + ["brake-corner", "ordinary-dry"] if sc in opts.scenarios]):
            figs.append(("β RMSE, warm", "family-beta-fy.png"))
    if figs:
        L += ["## Distributions", ""]
        for cap, f in figs:
            L += ["![%s](%s)" % (cap, f), ""]
    if opts.closing and os.path.exists(opts.closing):
        with open(opts.closing) as f:
            L += [f.read().rstrip(), ""]
    L += ["## Per car", "", "Car, its user's stiffness errors (front / rear, of the effective "
          "value), then warm μ RMSE from the excitation on chicane60 / slalom-wet / sine-snow.", "",
          "| car | mass (kg) | C front (kN/rad) | C rear | MF C | MF E | user C err | μ RMSE |",
          "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    wm = "warm" if "warm" in modes else modes[0]
    for c in cars:
        rr = [next((r.get("mu_rmse_exc") for r in rows if r["car"] == c["index"]
                    and r["scenario"] == sc and r["mode"] == wm), None)
              for sc in ("chicane60", "slalom-wet", "sine-snow")]
        cu = c["exact"] if opts.exact and c.get("exact") else c["user"]
        ef = float(cu["Vehicle.CorneringStiffnessFront"]) / c["c_eff_front"] - 1
        er = float(cu["Vehicle.CorneringStiffnessRear"]) / c["c_eff_rear"] - 1
        L.append("| %d | %.0f | %.1f | %.1f | %.2f | %.2f | %+.0f %% / %+.0f %% | %s |" % (
            c["index"], c["truth"]["vehicle"]["mass_kg"], c["c_eff_front"] / 1e3,
            c["c_eff_rear"] / 1e3, c["draw"]["mf_c"], c["draw"]["mf_e"], 100 * ef, 100 * er,
            " / ".join("–" if x is None else "%.3f" % x for x in rr)))
    with open(opts.report, "w") as f:
        f.write("\n".join(L) + "\n")
    if opts.csv:
        with open(opts.csv, "w") as f:
            keys = ["car", "scenario", "mode"] + [m[0] for m in METRICS]
            f.write(",".join(keys) + "\n")
            for r in rows:
                f.write(",".join("" if r.get(k) is None else str(r[k]) for k in keys) + "\n")
    print("family: wrote %s" % opts.report)
    for name, fig, ok in issue_targets(rows, modes):
        print("%-8s %s: %s" % ("met" if ok else "MISSED", name, fig))
    return 0


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("mode", choices=["report", "check", "write"])
    p.add_argument("--gripd", required=True)
    p.add_argument("--gripsim", required=True)
    p.add_argument("--dbc", required=True)
    p.add_argument("--base-conf", required=True, help="conf/gripd-sim.conf")
    p.add_argument("--nominal", required=True,
                   help="tests/sim/accuracy/nominal.conf: the [Vehicle] keys the car's values replace")
    p.add_argument("--cars", type=int, default=30)
    p.add_argument("--seed", type=int, default=11)
    p.add_argument("--scenarios", nargs="*", default=SCENARIO_NAMES)
    p.add_argument("--modes", nargs="*", default=None,
                   help="cold warm warm-state (default: all gripd supports)")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--report", default="docs/accuracy/family.md")
    p.add_argument("--plots", action="store_true")
    p.add_argument("--closing", help="Markdown appended after the tables")
    p.add_argument("--csv", help="report: every run's figures as CSV")
    p.add_argument("--no-reference", dest="reference", action="store_false",
                   help="report: leave out gripsim's own car with nominal.conf")
    p.add_argument("--build-note", default="double, Release")
    p.add_argument("--targets", help="check/write: targets-family-<real>.txt")
    p.add_argument("--margin", type=float, default=0.10,
                   help="check: relative margin (plus an absolute one per figure)")
    p.add_argument("--set", action="append", default=[],
                   help="Vehicle.Key=value for every car's configuration")
    p.add_argument("--exact", action="store_true",
                   help="configure every car as it is (no user's errors): what the "
                        "configuration's errors cost, against the default")
    p.add_argument("--scale", action="append", default=[],
                   help="Vehicle.Key=factor: every car's configured value times factor")
    p.add_argument("--work", help="keep intermediate files here")
    p.add_argument("--keep", action="store_true", help="keep the logs")
    opts = p.parse_args()
    for s in opts.scenarios:
        if s not in SCENARIO_NAMES:
            sys.exit("family: unknown scenario %s (%s)" % (s, " ".join(SCENARIO_NAMES)))
    has_state = gripd_has_state(opts.gripd)
    opts.state_note = None
    if opts.modes is None:
        opts.modes = ["cold", "warm"] + (["warm-state"] if has_state else [])
    if "warm-state" in opts.modes and not has_state:
        opts.modes.remove("warm-state")
    if not has_state:
        opts.state_note = ("This gripd's offline mode has no `--state FILE` (not in `gripd --help`): "
                           "the warm-state mode (a separate warm-up log, then the scenario with the "
                           "state file) was not run.")
        print("family: %s" % opts.state_note)
    opts.defaults_text = run([opts.gripsim, "--print-params"]).stdout
    with tempfile.TemporaryDirectory(prefix="gripd-family-") as tmp:
        opts.work = opts.work or tmp
        os.makedirs(opts.work, exist_ok=True)
        if opts.mode == "report":
            return mode_report(opts)
        opts.reference = False
        if not opts.targets:
            sys.exit("family: %s needs --targets" % opts.mode)
        return mode_check(opts, opts.mode == "write")


if __name__ == "__main__":
    sys.exit(main())
