#!/usr/bin/env python3
"""gripd's accuracy evaluation: gripsim scenario -> candump log -> gripd
offline (the daemon's real path) -> estimate frames -> decoded with cantools
-> aligned with gripsim's truth CSV by time stamp -> figures, report, plots.

Modes (see --help):
  report   every scenario, the robustness sweep and the option study, written
           as docs/accuracy/report.md with gnuplot PNGs (scripts/evaluate.sh)
  table    one scenario (default chicane60), its table printed (scripts/demo.sh)
  check    the chicane's RMSEs against a committed baseline file; exit 1 when
           any grew by more than the tolerance (the ctest `accuracy`)
  baseline write that baseline file

Everything is deterministic: gripsim's seed is fixed, gripd reads no clock.
"""
import argparse
import csv
import math
import os
import subprocess
import sys
import tempfile

import cantools

SCENARIOS = ["chicane60", "chicane80", "chicane-severe", "slalom-wet", "sine-snow",
             "mu-step", "straight-brake", "circle"]
WHEELS = ["11", "12", "21", "22"]
QUANTS = ["beta", "fy11", "fy12", "fy21", "fy22", "mu"]
UNIT = {"beta": "deg", "mu": "", **{"fy" + w: "N" for w in WHEELS}}

# Lateral excitation starts when the true lateral acceleration first exceeds
# this (m/s^2, 5 % of g): below it no tyre is near its knee.
EXCITE_AY = 0.5
MU_BAND = 0.1          # "within 0.1 of the truth"
MU_DWELL_S = 1.0       # ... and staying there this long counts as having reached it
SKIP_S = 1.0           # "after the first second"

# The accuracy targets of each scenario.
T_BETA_RMSE_DEG = 0.3
T_FY_RMSE_N = 250.0
T_MU_RMSE = 0.07
T_BETA_MAX_DEG = 1.0
T_MU_CONV_S = {"default": 3.0, "sine-snow": 6.0}
T_MU_STEP_S = 2.0
T_UNOBS_SHARE = 0.90

# The paper's Table I (Cheng et al. 2011), chicane at 60 km/h, dry.
PAPER = {"beta": 0.961, "fy11": 295.0, "fy12": 342.0, "fy21": 350.0, "fy22": 308.0,
         "mu": 0.070}


def ts_us(text):
    """'1767225600.002000' -> 1767225600002000, exactly (no float)."""
    sec, _, frac = text.partition(".")
    frac = (frac + "000000")[:6]
    return int(sec) * 1000000 + int(frac)


# ---- running the pipeline -------------------------------------------------

def make_config(base_conf, nominal_conf, overrides, path):
    """conf/gripd-sim.conf + the nominal [Vehicle] (+ [Tuning]) with
    overrides {"Vehicle.Mass": "1700", "Tuning.SigmaAlpha": "1e-3", ...}."""
    sections = {}
    order = []
    cur = None
    with open(nominal_conf) as f:
        for line in f:
            s = line.strip()
            if s.startswith("[") and s.endswith("]"):
                cur = s[1:-1]
                if cur not in sections:
                    sections[cur] = []
                    order.append(cur)
            elif s and not s.startswith("#") and cur is not None:
                k, _, v = s.partition("=")
                sections[cur].append([k.strip(), v.strip()])
    for key, val in overrides.items():
        sec, _, k = key.partition(".")
        if sec not in sections:
            sections[sec] = []
            order.append(sec)
        for kv in sections[sec]:
            if kv[0] == k:
                kv[1] = val
                break
        else:
            sections[sec].append([k, val])
    with open(base_conf) as f:
        text = f.read()
    text += "\n# ---- evaluation: nominal parameters (tests/sim/accuracy/nominal.conf)\n"
    for sec in order:
        text += "[%s]\n" % sec
        for k, v in sections[sec]:
            text += "%s=%s\n" % (k, v)
    with open(path, "w") as f:
        f.write(text)


def run(cmd):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit("evaluate: %s failed (%d):\n%s" % (" ".join(cmd), r.returncode, r.stderr))
    return r


def simulate(args, scenario, work):
    """gripsim once per scenario and work folder (the truth never changes)."""
    log = os.path.join(work, scenario + ".log")
    truth = os.path.join(work, scenario + ".csv")
    if not (os.path.exists(log) and os.path.exists(truth)):
        run([args.gripsim, "--scenario", scenario, "--seed", str(args.seed),
             "--log", log, "--truth", truth])
    return log, truth


def estimate(args, scenario, work, overrides, gripd=None, tag="nominal"):
    """One scenario through gripd offline; returns the aligned series."""
    log, truth = simulate(args, scenario, work)
    conf = os.path.join(work, "%s-%s.conf" % (scenario, tag))
    out = os.path.join(work, "%s-%s.out" % (scenario, tag))
    dump = os.path.join(work, "%s-%s.est" % (scenario, tag))
    make_config(args.base_conf, args.nominal, overrides, conf)
    run([gripd or args.gripd, "--config", conf, "--dbc-input", args.dbc,
         "--dbc-output", args.dbc, "--input", log, "--output", out,
         "--dump-estimates", dump, "--quiet"])
    return align(args, truth, out, dump)


def decode_frames(dbc, out):
    """Estimate frames by time stamp: {t_us: {signal: value}}."""
    frames = {}
    with open(out) as f:
        for line in f:
            parts = line.split()
            if len(parts) < 3 or not parts[0].startswith("("):
                continue
            t = ts_us(parts[0][1:-1])
            fid, _, data = parts[2].partition("#")
            sig = dbc.decode_message(int(fid, 16), bytes.fromhex(data),
                                     decode_choices=False)
            frames.setdefault(t, {}).update(sig)
    return frames


def align(args, truth_csv, out, dump):
    dbc = cantools.database.load_file(args.dbc)
    frames = decode_frames(dbc, out)
    nis = {}
    nonfinite = 0
    with open(dump) as f:
        rd = csv.DictReader(f)
        for row in rd:
            vals = [float(v) for k, v in row.items() if k not in ("t_us", "status")]
            if not all(math.isfinite(v) for v in vals):
                nonfinite += 1
            nis[int(row["t_us"])] = float(row["nis"])
    d = {k: [] for k in ["t", "ay", "valid", "obs", "nis", "nis_frame"]}
    for q in QUANTS:
        d[q + "_true"] = []
        d[q + "_est"] = []
        d[q + "_sd"] = []
    missing = 0
    with open(truth_csv) as f:
        for row in csv.DictReader(f):
            t = ts_us(row["time"])
            fr = frames.get(t)
            if fr is None or "GRIPD_SS_BETA" not in fr or "GRIPD_FY_11" not in fr \
                    or "GRIPD_FYSD_11" not in fr:
                missing += 1
                continue
            d["t"].append(float(row["t_s"]))
            d["ay"].append(float(row["ay_mps2"]))
            d["valid"].append(int(fr["GRIPD_SS_VALID"]))
            d["obs"].append(int(fr["GRIPD_SS_MU_OBSERVABLE"]))
            d["nis"].append(nis.get(t, float("nan")))
            d["nis_frame"].append(float(fr["GRIPD_SS_NIS"]))
            d["beta_true"].append(math.degrees(float(row["beta_rad"])))
            d["beta_est"].append(float(fr["GRIPD_SS_BETA"]))
            d["beta_sd"].append(float(fr["GRIPD_SS_BETA_SD"]))
            for w in WHEELS:
                d["fy%s_true" % w].append(float(row["fy%s_n" % w]))
                d["fy%s_est" % w].append(float(fr["GRIPD_FY_" + w]))
                d["fy%s_sd" % w].append(float(fr["GRIPD_FYSD_" + w]))
            d["mu_true"].append(float(row["mu"]))
            d["mu_est"].append(float(fr["GRIPD_SS_MU"]))
            d["mu_sd"].append(float(fr["GRIPD_SS_MU_SD"]))
    d["missing"] = missing
    d["nonfinite"] = nonfinite
    return d


# ---- figures --------------------------------------------------------------

def rmse_max(d, q, t0=None, t1=None):
    e = [a - b for t, a, b in zip(d["t"], d[q + "_est"], d[q + "_true"])
         if (t0 is None or t >= t0) and (t1 is None or t <= t1)]
    if not e:
        return float("nan"), float("nan")
    return math.sqrt(sum(x * x for x in e) / len(e)), max(abs(x) for x in e)


def band_share(d, q, t0):
    """Share of samples after t0 whose truth lies inside estimate +- 2 sd."""
    n = k = 0
    for t, e, tr, sd in zip(d["t"], d[q + "_est"], d[q + "_true"], d[q + "_sd"]):
        if t >= t0:
            n += 1
            k += abs(e - tr) <= 2 * sd
    return k / n if n else float("nan")


def excitation_start(d):
    for t, ay in zip(d["t"], d["ay"]):
        if abs(ay) >= EXCITE_AY:
            return t
    return None


def mu_times(d, t0, t1=None):
    """From t0: (reached, held).  reached: the first time from which the
    estimate stays within MU_BAND of the truth for MU_DWELL_S (or to the end
    of the run), counted only once mu has been declared observable since t0
    (a prior that happens to be right, or a spike passing through the band,
    does not count); held: the time from which it stays within MU_BAND to the
    end of the run (or t1, when given)."""
    t = d["t"]
    if t1 is not None:
        k = sum(1 for x in t if x < t1)
        d = {q: d[q][:k] for q in ("t", "mu_est", "mu_true", "obs")}
        t = d["t"]
    inside = [abs(e - tr) <= MU_BAND + 1e-9 for e, tr in zip(d["mu_est"], d["mu_true"])]
    n = len(t)
    # run[i]: index of the first sample at or after i that is outside
    run = [n] * (n + 1)
    for i in range(n - 1, -1, -1):
        run[i] = run[i + 1] if inside[i] else i
    reached = held = None
    seen_obs = False
    for i in range(n):
        if t[i] < t0:
            continue
        seen_obs = seen_obs or d["obs"][i]
        if not inside[i] or not seen_obs:
            continue
        j = run[i]
        if reached is None and (j == n or t[j] - t[i] >= MU_DWELL_S):
            reached = t[i] - t0
        if j == n:
            held = t[i] - t0
            break
    return reached, held


def mu_step_time(d):
    """Time of the first change of the true mu (under the CG)."""
    for i in range(1, len(d["t"])):
        if abs(d["mu_true"][i] - d["mu_true"][i - 1]) > 0.05:
            return d["t"][i]
    return None


def chi2_band(k, p):
    """Wilson-Hilferty quantile of chi-square with k degrees of freedom."""
    z = {0.025: -1.959964, 0.975: 1.959964}[p]
    return k * (1 - 2 / (9 * k) + z * math.sqrt(2 / (9 * k))) ** 3


def metrics(d, scenario):
    m = {"n": len(d["t"]), "missing": d["missing"], "nonfinite": d["nonfinite"]}
    tex = excitation_start(d)
    m["t_excite"] = tex
    for q in QUANTS:
        m[q + "_rmse_all"], m[q + "_max_all"] = rmse_max(d, q)
        m[q + "_rmse"], m[q + "_max"] = rmse_max(d, q, SKIP_S)
        m[q + "_band"] = band_share(d, q, SKIP_S)
    t_step = mu_step_time(d) if scenario == "mu-step" else None
    if tex is not None:
        m["mu_rmse_exc"], m["mu_max_exc"] = rmse_max(d, "mu", tex)
        # before a step of the road's mu: until the step
        m["mu_first"], m["mu_settle"] = mu_times(d, tex, t_step)
    else:
        m["mu_rmse_exc"] = m["mu_max_exc"] = float("nan")
        m["mu_first"] = m["mu_settle"] = None
    m["t_step"] = None
    if scenario == "mu-step":
        ts = t_step
        m["t_step"] = ts
        if ts is not None:
            m["step_first"], m["step_settle"] = mu_times(d, ts)
    m["obs_share"] = sum(d["obs"]) / len(d["obs"]) if d["obs"] else float("nan")
    m["valid_share"] = sum(d["valid"]) / len(d["valid"]) if d["valid"] else float("nan")
    nis = [x for x in d["nis"] if math.isfinite(x) and x > 0]
    m["nis_n"] = len(nis)
    m["nis_mean"] = sum(nis) / len(nis) if nis else float("nan")
    nf = [x for x, y in zip(d["nis_frame"], d["nis"]) if math.isfinite(y) and y > 0]
    m["nis_frame_mean"] = sum(nf) / len(nf) if nf else float("nan")
    if nis:
        k = 3 * len(nis)
        m["nis_lo"] = chi2_band(k, 0.025) / len(nis)
        m["nis_hi"] = chi2_band(k, 0.975) / len(nis)
    else:
        m["nis_lo"] = m["nis_hi"] = float("nan")
    return m


def held_verdict(reached, held, lim):
    """True: reached and held in time; "reached": reached in time but not
    held to the end; False: not reached in time."""
    if reached is None or reached > lim:
        return False
    if held is not None and held <= lim:
        return True
    return "reached"


def verdict(ok):
    if ok == "reached":
        return "met when reached, **not held** to the end"
    return "met" if ok else "**missed**"


def targets(scenario, m):
    """[(target, figure, met)] for one scenario."""
    out = []
    if scenario == "chicane60":
        out.append(("beta RMSE after 1 s <= 0.3 deg", "%.3f deg" % m["beta_rmse"],
                    m["beta_rmse"] <= T_BETA_RMSE_DEG))
        for w in WHEELS:
            r = m["fy%s_rmse" % w]
            out.append(("Fy%s RMSE after 1 s <= 250 N" % w, "%.0f N" % r, r <= T_FY_RMSE_N))
        out.append(("mu RMSE after 1 s <= 0.07", "%.3f" % m["mu_rmse"],
                    m["mu_rmse"] <= T_MU_RMSE))
    out.append(("no NaN", "%d non-finite rows" % m["nonfinite"], m["nonfinite"] == 0))
    out.append(("beta never more than 1 deg off", "max %.3f deg" % m["beta_max_all"],
                m["beta_max_all"] <= T_BETA_MAX_DEG))
    if scenario not in ("straight-brake",):
        lim = T_MU_CONV_S.get(scenario, T_MU_CONV_S["default"])
        r = m["mu_first"]
        out.append(("mu within 0.1 of the truth within %.0f s of the excitation" % lim,
                    "reached %s, held from %s" % (sec(r), sec(m["mu_settle"])),
                    held_verdict(r, m["mu_settle"], lim)))
    if scenario == "mu-step":
        r = m.get("step_first")
        out.append(("after the step, mu within 0.1 of the new value within 2 s",
                    "reached %s, held from %s" % (sec(r), sec(m.get("step_settle"))),
                    held_verdict(r, m.get("step_settle"), T_MU_STEP_S)))
    if scenario == "straight-brake":
        u = 1 - m["obs_share"]
        out.append(("mu declared unobservable >= 90 % of the time", "%.1f %%" % (100 * u),
                    u >= T_UNOBS_SHARE))
    return out


# ---- output ---------------------------------------------------------------

def fmt(x, q):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    if q == "beta":
        return "%.3f" % x
    if q == "mu":
        return "%.3f" % x
    return "%.0f" % x


def table_rows(m):
    rows = []
    for q in QUANTS:
        name = {"beta": "β (deg)", "mu": "μ"}.get(q, "Fy%s (N)" % q[2:])
        rows.append("| %s | %s | %s | %s | %s | %.0f %% |" % (
            name, fmt(m[q + "_rmse_all"], q), fmt(m[q + "_max_all"], q),
            fmt(m[q + "_rmse"], q), fmt(m[q + "_max"], q), 100 * m[q + "_band"]))
    return rows


def scenario_md(scenario, m, plots_rel):
    L = ["## %s" % scenario, ""]
    L.append("| estimate | RMSE whole run | max whole run | RMSE after 1 s | max after 1 s "
             "| truth inside ±2σ after 1 s |")
    L.append("| --- | --- | --- | --- | --- | --- |")
    L += table_rows(m)
    L.append("")
    tex = m["t_excite"]
    items = []
    if tex is not None:
        items.append("lateral excitation (|ay| ≥ %.1f m/s²) from t = %.2f s; μ RMSE from "
                     "then on %.3f (max %.3f)" % (EXCITE_AY, tex, m["mu_rmse_exc"],
                                                  m["mu_max_exc"]))
        items.append("μ within 0.1 of the truth (after μ was first declared observable): "
                     "reached %s, held to the end%s from %s after the excitation starts"
                     % (sec(m["mu_first"]), " (of the first road, before the step)"
                        if m.get("t_step") else "", sec(m["mu_settle"])))
    else:
        items.append("no lateral excitation (|ay| stays below %.1f m/s²)" % EXCITE_AY)
    if m.get("t_step") is not None:
        items.append("μ step at t = %.2f s: within 0.1 of the new value reached %s, held "
                     "from %s after it" % (m["t_step"], sec(m["step_first"]),
                                           sec(m["step_settle"])))
    items.append("μ declared observable %.1f %% of the time (unobservable %.1f %%); "
                 "VALID %.1f %%" % (100 * m["obs_share"], 100 * (1 - m["obs_share"]),
                                   100 * m["valid_share"]))
    items.append("time-averaged NIS %.2f over %d updates (3 degrees of freedom; 95 %% band "
                 "[%.3f, %.3f]; from the frames' 0.1-quantised field: %.2f)" % (
                     m["nis_mean"], m["nis_n"], m["nis_lo"], m["nis_hi"], m["nis_frame_mean"]))
    items.append("%d estimate samples aligned with the truth; %d truth rows without an "
                 "estimate (before the first step); %d non-finite estimate rows" % (
                     m["n"], m["missing"], m["nonfinite"]))
    L += ["- " + s for s in items]
    L.append("")
    L.append("| target | figure | |")
    L.append("| --- | --- | --- |")
    for name, fig, ok in targets(scenario, m):
        L.append("| %s | %s | %s |" % (name, fig, verdict(ok)))
    L.append("")
    if plots_rel:
        L.append("[![%s: β, μ and the four lateral forces, estimate against truth](%s/%s.png)]"
                 "(%s/%s.svg)" % (scenario, plots_rel, scenario, plots_rel, scenario))
        L.append("")
    return L


def progress(what):
    """A progress line on a terminal (the report takes minutes), nothing otherwise."""
    if sys.stderr.isatty():
        sys.stderr.write("evaluate: %s\n" % what)


def sec(x):
    return "never" if x is None else "%.2f s" % x


# One figure per scenario, like the paper's figures 4-9 in one: beta and mu
# on top, the four lateral forces below (front left, front right / rear
# left, rear right as the car is seen from above).
PANELS = ["beta", "mu", "fy11", "fy12", "fy21", "fy22"]
PANEL_LABEL = {"beta": "sideslip angle β (deg)", "mu": "friction coefficient μ",
               "fy11": "lateral force Fy11, front left (N)",
               "fy12": "lateral force Fy12, front right (N)",
               "fy21": "lateral force Fy21, rear left (N)",
               "fy22": "lateral force Fy22, rear right (N)"}
C_TRUTH, C_EST, C_BAND = "#d62728", "#1f4fb4", "#c6d9f1"
C_OBS, C_INVALID = "#dff0d8", "#9e9e9e"
SVG_ROWS = 1000


def y_range(d, q):
    """The panel's y range: the truth and the estimate, and the ±2σ band
    after the first second as far as the curves' span beyond them (the
    start's band is the initial covariance and would flatten every curve);
    mu: its whole band, never less than 0..1.4, so that nothing is clipped."""
    tr, est, sd = d[q + "_true"], d[q + "_est"], d[q + "_sd"]
    if q == "mu":
        hi = max([1.4] + tr + [e + 2 * s for e, s in zip(est, sd)])
        lo = min([0.0] + tr + [e - 2 * s for e, s in zip(est, sd)])
        return lo, hi + 0.04 * (hi - lo)
    lo, hi = min(tr + est), max(tr + est)
    span = max(hi - lo, 0.2 if q == "beta" else 200.0)
    late = [(e - 2 * s, e + 2 * s) for t, e, s in zip(d["t"], est, sd) if t >= SKIP_S]
    if late:
        lo = min(lo, max(min(a for a, _ in late), lo - span))
        hi = max(hi, min(max(b for _, b in late), hi + span))
    pad = 0.06 * (hi - lo)
    return lo - pad, hi + pad


def runs(t, flags):
    """[(t0, t1)] of the stretches where flags holds, each sample counting
    for the time to the next one."""
    out = []
    start = None
    for i, f in enumerate(flags):
        if f and start is None:
            start = t[i]
        if start is not None and (not f or i == len(flags) - 1):
            out.append((start, t[i] if not f else t[-1]))
            start = None
    return out


def plot(d, scenario, outdir, work):
    """gnuplot: <scenario>.png and .svg, six panels; in each the estimate
    (blue) and its ±2σ band against the truth (red), shaded green where gripd
    declares μ observable and grey where its output is not VALID.  The band
    and the shading lie under the grid and the legend."""
    n = len(d["t"])
    dat = {"png": os.path.join(work, scenario + ".dat"),
           "svg": os.path.join(work, scenario + "-svg.dat")}
    # the SVG gets at most SVG_ROWS samples (about two per pixel of a panel),
    # so that it stays small enough to commit; the PNG gets every sample
    step = {"png": 1, "svg": max(1, -(-n // SVG_ROWS))}
    for ext, path in dat.items():
        with open(path, "w") as f:
            for i in sorted(set(range(0, n, step[ext])) | ({n - 1} if n else set())):
                row = [d["t"][i]]
                for q in PANELS:
                    row += [d[q + "_true"][i], d[q + "_est"][i], d[q + "_sd"][i]]
                f.write(" ".join("%.6g" % v for v in row + [d["obs"][i], d["valid"][i]]) + "\n")
    t_end = d["t"][-1] if d["t"] else 1.0
    tobs = "μ declared observable" + ("" if any(d["obs"]) else ": never")
    tinv = "output not VALID" + ("" if not all(d["valid"]) else ": never")
    body = ["unset object", "set multiplot title \"%s: gripd offline (nominal parameters) against gripsim's "
            "truth\" font ',12'" % scenario,
            # the legend, once for all panels: a plot of nothing across the top
            "unset border", "unset tics", "unset xlabel", "unset ylabel", "unset grid",
            "set xrange [0:1]", "set yrange [0:1]",
            "set lmargin at screen 0.03", "set rmargin at screen 0.97",
            "set tmargin at screen 0.945", "set bmargin at screen 0.905",
            "set key center center horizontal maxcols 5 maxrows 1 Left reverse box samplen 2 "
            "width -3 font ',10'",
            "plot NaN w filledcurves fc rgb '%s' fs solid 1.0 noborder t '%s', "
            "NaN w filledcurves fc rgb '%s' fs transparent solid 0.45 noborder t '%s', "
            "NaN w filledcurves fc rgb '%s' fs solid 1.0 noborder t 'estimate ± 2σ', "
            "NaN w l lw 2 lc rgb '%s' t 'truth', NaN w l lw 1.3 lc rgb '%s' t 'estimate'"
            % (C_OBS, tobs, C_INVALID, tinv, C_BAND, C_TRUTH, C_EST),
            "unset key", "set border", "set tics front"]
    # the shading: rectangles behind everything, the same in every panel
    k = 0
    for flags, colour, fill in ((d["obs"], C_OBS, "solid 1.0"),
                                ([not v for v in d["valid"]], C_INVALID, "transparent solid 0.45")):
        for t0, t1 in runs(d["t"], flags):
            k += 1
            body.append("set object %d rect from %g, graph 0 to %g, graph 1 behind "
                        "fc rgb '%s' fs %s noborder" % (k, t0, t1, colour, fill))
    body += [
            "set grid front lc rgb '#9a9a9a' lw 0.6 dt 3", "set xrange [0:%g]" % t_end]
    for j, q in enumerate(PANELS):
        lo, hi = y_range(d, q)
        c = 2 + 3 * j
        row, col = divmod(j, 2)
        left = 0.07 + 0.5 * col
        top = 0.865 - 0.29 * row
        body += ["set lmargin at screen %.3f" % left, "set rmargin at screen %.3f" % (left + 0.415),
                 "set tmargin at screen %.3f" % top, "set bmargin at screen %.3f" % (top - 0.225),
                 "set yrange [%g:%g]" % (lo, hi), "set ylabel '%s'" % PANEL_LABEL[q],
                 "set xlabel '%s'" % ("time (s)" if row == 2 else "")]
        body.append(
            "plot '{{dat}}' u 1:(${e}-2*${s}):(${e}+2*${s}) w filledcurves "
            "fc rgb '{cband}' fs transparent solid 0.8 noborder notitle, "
            "'' u 1:{tr} w l lw 2 lc rgb '{ctr}' notitle, "
            "'' u 1:{e} w l lw 1.3 lc rgb '{cest}' notitle".format(
                e=c + 1, s=c + 2, tr=c, cband=C_BAND, ctr=C_TRUTH, cest=C_EST))
    body.append("unset multiplot")
    gp = []
    for term, ext in (("pngcairo size 1400,1000 font 'DejaVu Sans,10'", "png"),
                      ("svg size 1400,1000 dynamic font 'DejaVu Sans,10' background '#ffffff'",
                       "svg")):
        gp += ["set terminal " + term,
               "set output '%s'" % os.path.join(outdir, "%s.%s" % (scenario, ext))]
        gp += [line.replace("{dat}", dat[ext]) for line in body]
        gp.append("set output")
    script = os.path.join(work, scenario + ".gp")
    with open(script, "w") as f:
        f.write("\n".join(gp) + "\n")
    run(["gnuplot", script])


# ---- the sweep and the option study ----------------------------------------

def nominal_value(args, key):
    sec_, _, k = key.partition(".")
    cur = None
    with open(args.nominal) as f:
        for line in f:
            s = line.strip()
            if s.startswith("["):
                cur = s[1:-1]
            elif cur == sec_ and s.startswith(k + "="):
                return float(s.split("=", 1)[1])
    raise KeyError(key)


def sweep_variants(args):
    cf = nominal_value(args, "Vehicle.CorneringStiffnessFront")
    cr = nominal_value(args, "Vehicle.CorneringStiffnessRear")
    m = nominal_value(args, "Vehicle.Mass")
    v = [("nominal", {}, None)]
    for k in (0.85, 1.15):
        v.append(("cornering stiffness ×%.2f" % k,
                  {"Vehicle.CorneringStiffnessFront": "%.0f" % (cf * k),
                   "Vehicle.CorneringStiffnessRear": "%.0f" % (cr * k)}, None))
    for k in (0.9, 1.1):
        v.append(("mass ×%.2f" % k, {"Vehicle.Mass": "%.0f" % (m * k)}, None))
    if args.gripd_float:
        v.append(("float build", {}, args.gripd_float))
    for a in ("1", "0.5", "0.1", "1e-3"):
        v.append(("α = %s" % a, {"Tuning.SigmaAlpha": a}, None))
    v.append(("Dugoff tyre (the paper's)", {"Vehicle.TyreModel": "dugoff"}, None))
    # the truth's stiffness at its static loads (docs/sim.md, sim/truth.ini):
    # shows how far the nominal -7 % is from the truth's, and what it does
    truth_c = {"Vehicle.CorneringStiffnessFront": "63300",
               "Vehicle.CorneringStiffnessRear": "56600"}
    v.append(("cornering stiffness = the truth's at static load", dict(truth_c), None))
    v.append(("the same with the Dugoff tyre", dict(truth_c, **{"Vehicle.TyreModel": "dugoff"}),
              None))
    for n in ("2.5", "3.5"):
        v.append(("tyre shape n = %s" % n, {"Vehicle.TyreShape": n}, None))
    v.append(("static roll (RollFrequency 0)", {"Vehicle.RollFrequency": "0"}, None))
    v.append(("roll mode 1.2 Hz", {"Vehicle.RollFrequency": "1.2"}, None))
    v.append(("roll mode 2.5 Hz", {"Vehicle.RollFrequency": "2.5"}, None))
    v.append(("initial μ 1.0 (the truth's, for comparison)", {"Tuning.InitialMu": "1.0"}, None))
    return v


def option_variants():
    return [
        ("as configured", {}),
        ("Dugoff tyre (the paper's)", {"Vehicle.TyreModel": "dugoff"}),
        ("tyre shape n = 2.5", {"Vehicle.TyreShape": "2.5"}),
        ("tyre shape n = 3.5", {"Vehicle.TyreShape": "3.5"}),
        ("static roll (RollFrequency 0)", {"Vehicle.RollFrequency": "0"}),
        ("α = 1e-3", {"Tuning.SigmaAlpha": "1e-3"}),
        ("ay-gain state on", {"Tuning.EstimateAyGain": "yes"}),
        ("constant stiffness (load sensitivity 0)",
         {"Vehicle.CorneringStiffnessLoadSensitivity": "0"}),
        ("load sensitivity 0.75 (the truth's)",
         {"Vehicle.CorneringStiffnessLoadSensitivity": "0.75"}),
        ("no roll correction (roll gradient 0)", {"Vehicle.RollGradient": "0"}),
    ]


def short_figs(m):
    return "%.3f | %.0f | %.0f | %.0f | %.0f | %.3f | %.3f" % (
        m["beta_rmse"], m["fy11_rmse"], m["fy12_rmse"], m["fy21_rmse"], m["fy22_rmse"],
        m["mu_rmse"], m["mu_rmse_exc"])


# ---- modes ----------------------------------------------------------------

def chicane_table(m, scenario):
    L = ["| RMSE on %s after 1 s | gripd | paper (Table I) |" % scenario,
         "| --- | --- | --- |"]
    for q in QUANTS:
        name = {"beta": "β (deg)", "mu": "μ"}.get(q, "Fy%s (N)" % q[2:])
        L.append("| %s | %s | %s |" % (name, fmt(m[q + "_rmse"], q), fmt(PAPER[q], q)))
    return L


def mode_table(args, work):
    d = estimate(args, args.scenario, work, dict(kv.split("=", 1) for kv in args.set))
    m = metrics(d, args.scenario)
    print("gripsim %s (seed %d) -> candump log -> gripd --input (offline mode, nominal "
          "parameters of %s) -> estimate frames decoded with cantools, against the truth "
          "(%d samples)\n" % (args.scenario, args.seed, os.path.basename(args.nominal), m["n"]))
    print("\n".join(chicane_table(m, args.scenario)))
    print()
    if m["t_excite"] is None:
        print("no lateral excitation in this run")
    else:
        print("μ RMSE from the start of lateral excitation (t = %.2f s): %.3f"
              % (m["t_excite"], m["mu_rmse_exc"]))
    print("time-averaged NIS %.2f (95 %% band [%.3f, %.3f])"
          % (m["nis_mean"], m["nis_lo"], m["nis_hi"]))
    bad = 0
    for name, fig, ok in targets(args.scenario, m):
        print("%-58s %-36s %s" % (name, fig, verdict(ok).replace("**", "")))
        bad += not ok
    return 0


def mode_targets(args, work, write):
    """Every scenario's accuracy targets against a committed expectation: a
    target recorded as met (or reached) that is missed now fails; one
    recorded as missed that is met now is reported, so that the file can be
    updated (scripts/evaluate.sh --baseline writes it)."""
    overrides = dict(kv.split("=", 1) for kv in args.set)
    now = {}
    for sc in args.scenarios:
        m = metrics(estimate(args, sc, work, overrides), sc)
        for name, fig, ok in targets(sc, m):
            state = "reached" if ok == "reached" else ("met" if ok else "missed")
            now[(sc, name)] = (state, fig)
    if write:
        with open(args.baseline, "w") as f:
            f.write("# gripd accuracy targets per scenario, seed %d, through gripd\n"
                    "# offline with tests/sim/accuracy/nominal.conf: met, reached (met but not\n"
                    "# held to the end) or missed.  Regenerate (and review the diff):\n"
                    "#   scripts/evaluate.sh --baseline\n" % args.seed)
            for (sc, name), (state, fig) in now.items():
                f.write("%s | %s | %s\n" % (sc, name, state))
        print("evaluate: wrote %s" % args.baseline)
        return 0
    want = {}
    with open(args.baseline) as f:
        for line in f:
            if line.strip() and not line.startswith("#"):
                sc, name, state = [x.strip() for x in line.split("|")]
                want[(sc, name)] = state
    bad = 0
    for key, state in want.items():
        got, fig = now.get(key, ("absent", "-"))
        rank = {"missed": 0, "absent": 0, "reached": 1, "met": 2}
        if rank[got] < rank[state]:
            print("FAIL %s: %s: was %s, now %s (%s)" % (key[0], key[1], state, got, fig))
            bad += 1
        elif rank[got] > rank[state]:
            print("better %s: %s: was %s, now %s (%s): update %s"
                  % (key[0], key[1], state, got, fig, args.baseline))
        else:
            print("ok   %s: %s: %s (%s)" % (key[0], key[1], got, fig))
    for key in now:
        if key not in want:
            print("FAIL %s: %s: not in %s" % (key[0], key[1], args.baseline))
            bad += 1
    if bad:
        print("evaluate: %d target(s) worse than %s" % (bad, args.baseline))
        return 1
    print("evaluate: every target as good as %s" % args.baseline)
    return 0


BASE_KEYS = ["beta_rmse", "fy11_rmse", "fy12_rmse", "fy21_rmse", "fy22_rmse", "mu_rmse",
             "mu_rmse_exc", "beta_rmse_all"]


def mode_baseline(args, work, write):
    overrides = dict(kv.split("=", 1) for kv in args.set)
    d = estimate(args, args.scenario, work, overrides)
    m = metrics(d, args.scenario)
    if write:
        with open(args.baseline, "w") as f:
            f.write("# gripd accuracy baseline: RMSEs of %s (seed %d) through gripd offline\n"
                    "# with tests/sim/accuracy/nominal.conf.  Regenerate (and review the diff):\n"
                    "#   scripts/evaluate.sh --baseline\n" % (args.scenario, args.seed))
            for k in BASE_KEYS:
                f.write("%s %.6g\n" % (k, m[k]))
        print("evaluate: wrote %s" % args.baseline)
        return 0
    base = {}
    with open(args.baseline) as f:
        for line in f:
            if line.strip() and not line.startswith("#"):
                k, v = line.split()
                base[k] = float(v)
    bad = 0
    grown = []
    for k in BASE_KEYS:
        if k not in base:
            print("FAIL %s: not in %s" % (k, args.baseline))
            bad += 1
            continue
        lim = base[k] * (1 + args.tolerance)
        ok = math.isfinite(m[k]) and m[k] <= lim
        print("%s %-14s %10.4f  baseline %10.4f  limit %10.4f" % (
            "ok  " if ok else "FAIL", k, m[k], base[k], lim))
        bad += not ok
        if not ok:
            grown.append(k)
    if m["nonfinite"]:
        print("FAIL %d non-finite estimates" % m["nonfinite"])
        bad += 1
    if bad:
        print("evaluate: %d RMSE(s) grew by more than %.0f %% over %s: %s"
              % (bad, 100 * args.tolerance, args.baseline, " ".join(grown)))
        return 1
    print("evaluate: every RMSE within %.0f %% of %s" % (100 * args.tolerance, args.baseline))
    return 0


def verdict_short(ok):
    return {True: "met", False: "**missed**"}.get(ok, "reached, **not held**")


def headline_md(allm, scenarios):
    """The report's first screen: chicane60 against Table I and the targets,
    then one line per scenario with its targets and its figure."""
    m = allm["chicane60"]
    L = ["| chicane60, RMSE after 1 s | gripd | paper (Table I) | target | |",
         "| --- | --- | --- | --- | --- |"]
    lim = {"beta": T_BETA_RMSE_DEG, "mu": T_MU_RMSE, **{"fy" + w: T_FY_RMSE_N for w in WHEELS}}
    for q in QUANTS:
        name = {"beta": "β (deg)", "mu": "μ"}.get(q, "Fy%s (N)" % q[2:])
        L.append("| %s | %s | %s | ≤ %g | %s |" % (
            name, fmt(m[q + "_rmse"], q), fmt(PAPER[q], q), lim[q],
            verdict_short(m[q + "_rmse"] <= lim[q])))
    L.append("| μ from the start of steering (t = %s) | %s | %s (its run starts with the "
             "manoeuvre) | | |" % (sec(m["t_excite"]), fmt(m["mu_rmse_exc"], "mu"),
                                    fmt(PAPER["mu"], "mu")))
    L += ["", "| scenario | β RMSE (deg) | Fy RMSE, mean of the four (N) | μ RMSE from the "
          "start of steering | μ declared observable | targets met | figure |",
          "| --- | --- | --- | --- | --- | --- | --- |"]
    for s in scenarios:
        m = allm[s]
        t = targets(s, m)
        met = sum(1 for _, _, ok in t if ok is True)
        missed = [name for name, _, ok in t if ok is not True]
        L.append("| %s | %s | %.0f | %s | %.0f %% | %d of %d%s | [PNG](%s.png), [SVG](%s.svg) |" % (
            s, fmt(m["beta_rmse"], "beta"), sum(m["fy%s_rmse" % w] for w in WHEELS) / 4,
            fmt(m["mu_rmse_exc"], "mu"), 100 * m["obs_share"], met, len(t),
            "; missed: " + ", ".join(missed) if missed else "", s, s))
    return L


def mode_report(args, work):
    os.makedirs(args.outdir, exist_ok=True)
    allm = {}
    summary = []
    for i, s in enumerate(args.scenarios):
        progress("scenario %s (%d of %d)" % (s, i + 1, len(args.scenarios)))
        d = estimate(args, s, work, {})
        m = metrics(d, s)
        allm[s] = m
        if args.plots:
            plot(d, s, args.outdir, work)
        for name, fig, ok in targets(s, m):
            summary.append("| %s | %s | %s | %s |" % (s, name, fig, verdict(ok)))
    L = ["# gripd accuracy report", "",
         "gripd offline on every gripsim scenario against the simulator's truth, with the "
         "nominal parameters a user would configure (not the truth's). Generated by "
         "`scripts/evaluate.sh`; build: %s. First the paper's manoeuvre (chicane60) against "
         "its Table I and against the accuracy targets, then every scenario in one line; the "
         "details, the robustness sweep and the option study follow." % args.build_note, ""]
    if "chicane60" in allm:
        L += headline_md(allm, args.scenarios) + [""]
    L += ["## How the figures are made", "",
         "Generated by `scripts/evaluate.sh` (tests/sim/accuracy/evaluate.py): every gripsim "
         "scenario (seed %d) is written as a candump log, run through `gripd --input` "
         "(offline mode, the daemon's own path: DBC decode, E2E checks, supervision, "
         "observer, DBC encode), and the estimate frames are decoded with cantools and "
         "aligned with gripsim's truth CSV by time stamp. The observer runs with the "
         "nominal parameters of docs/sim.md (`tests/sim/accuracy/nominal.conf`), "
         "not the truth's, and the core's default tuning." % args.seed, "",
         "Figures: β in degrees, forces in newtons, μ unitless; \"after 1 s\" leaves out "
         "the first second of the run (the filter's start). NIS is unquantised (gripd's "
         "`--dump-estimates`); the frames carry it in steps of 0.1. Each scenario has one "
         "figure (PNG, and SVG to zoom into), like the paper's figures 4 to 9 in one: the "
         "estimate (blue) with its ±2σ band against the truth (red), shaded green where "
         "gripd declares μ observable and grey where its output is not VALID.", ""]
    if "chicane60" in allm:
        L += ["## The paper's chicane", "",
              "The paper's run starts with the manoeuvre; gripsim's chicane starts with "
              "%.1f s of straight driving (the 60 m run-up and the entry lane), "
              "during which μ is unobservable "
              "and stays at its prior (0.8 against the true 1.0). μ RMSE from the start of "
              "lateral excitation: %.3f." % (allm["chicane60"]["t_excite"],
                                             allm["chicane60"]["mu_rmse_exc"]), ""]
    L += ["## Targets", "", "| scenario | target | figure | |",
          "| --- | --- | --- | --- |"] + summary + [""]
    if args.closing:
        with open(args.closing) as f:
            L += [f.read().rstrip(), ""]
    if args.sweep and "chicane60" in args.scenarios:
        progress("robustness sweep")
        L += ["## Robustness sweep on chicane60", "",
              "RMSE after 1 s; μ also from the start of lateral excitation (μ exc).", "",
              "| variant | β (deg) | Fy11 (N) | Fy12 (N) | Fy21 (N) | Fy22 (N) | μ | μ exc |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |"]
        for i, (name, ov, bin_) in enumerate(sweep_variants(args)):
            d = estimate(args, "chicane60", work, ov, gripd=bin_, tag="sweep%d" % i)
            m = metrics(d, "chicane60")
            L.append("| %s | %s |" % (name, short_figs(m)))
        L.append("")
    if args.seeds > 1 and "chicane60" in args.scenarios:
        L += ["## chicane60 over gripsim's noise seeds", "",
              "The same run with sensor-noise seeds 1..%d (the report's figures use seed %d): "
              "RMSE after 1 s, smallest and largest over the seeds." % (args.seeds, args.seed),
              "", "| figure | min | max |", "| --- | --- | --- |"]
        ms = []
        progress("chicane60 over %d seeds" % args.seeds)
        for seed in range(1, args.seeds + 1):
            w = os.path.join(work, "seed%d" % seed)
            os.makedirs(w, exist_ok=True)
            a = argparse.Namespace(**vars(args))
            a.seed = seed
            ms.append(metrics(estimate(a, "chicane60", w, {}, tag="seed"), "chicane60"))
        for q in QUANTS + ["mu_exc"]:
            k = "mu_rmse_exc" if q == "mu_exc" else q + "_rmse"
            name = {"beta": "β (deg)", "mu": "μ", "mu_exc": "μ from the excitation"}.get(
                q, "Fy%s (N)" % q[2:])
            qq = "mu" if q == "mu_exc" else q
            L.append("| %s | %s | %s |" % (name, fmt(min(m[k] for m in ms), qq),
                                          fmt(max(m[k] for m in ms), qq)))
        r = [m["mu_first"] for m in ms]
        L.append("| μ reached within 0.1 (s after the excitation) | %s | %s |" % (
            sec(min(r)) if None not in r else "never", sec(max(r)) if None not in r else "never"))
        L.append("")
    if args.options:
        L += ["## Model options on gripsim's truth (the options known to matter)", "",
              "Per scenario, after 1 s: β RMSE (deg) / mean of the front forces' RMSEs (N) / "
              "μ RMSE from the excitation on / the time for μ to reach 0.1 of the truth, "
              "and the time from which it holds there (mu-step: after the step).", ""]
        scen = ["chicane60", "chicane-severe", "slalom-wet", "sine-snow", "mu-step"]
        L.append("| variant | " + " | ".join(scen) + " |")
        L.append("| --- |" + " --- |" * len(scen))
        for i, (name, ov) in enumerate(option_variants()):
            progress("model option %d of %d" % (i + 1, len(option_variants())))
            cells = []
            for s in scen:
                d = estimate(args, s, work, ov, tag="opt%d" % i)
                m = metrics(d, s)
                r, h = ((m["step_first"], m["step_settle"]) if s == "mu-step"
                        else (m["mu_first"], m["mu_settle"]))
                cells.append("%.2f / %.0f / %.3f / %s, %s" % (
                    m["beta_rmse"], (m["fy11_rmse"] + m["fy12_rmse"]) / 2, m["mu_rmse_exc"],
                    "never" if r is None else "%.1f s" % r,
                    "never" if h is None else "%.1f s" % h))
            L.append("| %s | %s |" % (name, " | ".join(cells)))
        L.append("")
    for s in args.scenarios:
        L += scenario_md(s, allm[s], "." if args.plots else None)
    with open(os.path.join(args.outdir, "report.md"), "w") as f:
        f.write("\n".join(L))
    print("evaluate: wrote %s" % os.path.join(args.outdir, "report.md"))
    if "chicane60" in allm:
        print("\n".join(chicane_table(allm["chicane60"], "chicane60")))
    return 0


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("mode", choices=["report", "table", "check", "baseline", "targets",
                                    "targets-baseline"])
    p.add_argument("--gripd", required=True)
    p.add_argument("--gripd-float", help="a float build's gripd for the sweep")
    p.add_argument("--gripsim", required=True)
    p.add_argument("--dbc", required=True)
    p.add_argument("--base-conf", required=True, help="conf/gripd-sim.conf")
    p.add_argument("--nominal", required=True, help="tests/sim/accuracy/nominal.conf")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--scenario", default="chicane60")
    p.add_argument("--scenarios", nargs="*", default=SCENARIOS)
    p.add_argument("--outdir", default="docs/accuracy")
    p.add_argument("--plots", action="store_true")
    p.add_argument("--sweep", action="store_true")
    p.add_argument("--options", action="store_true")
    p.add_argument("--seeds", type=int, default=1,
                   help="report: chicane60 over noise seeds 1..N as well")
    p.add_argument("--closing", help="Markdown appended after the targets")
    p.add_argument("--build-note", default="double, Release")
    p.add_argument("--baseline")
    p.add_argument("--tolerance", type=float, default=0.10)
    p.add_argument("--set", action="append", default=[],
                   help="Section.Key=value override (check/baseline), e.g. "
                        "Tuning.SigmaAlpha=1e-3")
    p.add_argument("--work", help="keep intermediate files here")
    args = p.parse_args()
    with tempfile.TemporaryDirectory(prefix="gripd-eval-") as tmp:
        work = args.work or tmp
        os.makedirs(work, exist_ok=True)
        if args.mode == "report":
            return mode_report(args, work)
        if args.mode == "table":
            return mode_table(args, work)
        if args.mode in ("targets", "targets-baseline"):
            if not args.baseline:
                sys.exit("evaluate: %s needs --baseline" % args.mode)
            return mode_targets(args, work, args.mode == "targets-baseline")
        if not args.baseline:
            sys.exit("evaluate: %s needs --baseline" % args.mode)
        return mode_baseline(args, work, args.mode == "baseline")


if __name__ == "__main__":
    sys.exit(main())
