#!/usr/bin/env python3
"""gripd's filter again in Python on filterpy's UnscentedKalmanFilter: the
same state and scaling, sigma points, process and measurement models, the
same mu grid and learning as src/core/observer.c runs them on gripd-bench's
chicane.  Reads gripd-bench-dump's CSV (the observer_sample inputs and
gripd's estimates per step), runs this filter on the inputs, checks its
estimates against gripd's within stated tolerances and prints the median
time per step.  Written from the equations of src/core/*.c and
docs/model.md; the C file each part follows is named beside it.

What is not here, because gripd-bench's run never reaches it: the UKF's
recovery ladder (jitter, reset), refused steps and input guards beyond the
valid flags, the low-speed hold other than the first start, the ay-gain
state (estimate_ay_gain 0), Dugoff and shapes other than n = 3.  The C
core's libm-free approximations (the sin/cos Taylor series, the cube root's
polynomial, the grid's own exp and log) are replaced by numpy's and math's
functions: they agree to 1e-11 or better.

Usage: bench_filterpy.py DUMP.csv [--mutate NAME] [--quiet]
Exit status: 0 agreement, 1 disagreement (the first bad step printed),
2 usage."""

import argparse
import csv
import math
import sys
import time

import numpy as np
from filterpy.kalman import MerweScaledSigmaPoints, UnscentedKalmanFilter

G = 9.80665

# enum observer_state (include/core/gripd/observer.h), 10 states (no ay gain)
VG, YAW, BETA, MU, CF, CR, FFL, FFR, FRL, FRR = range(10)
NX = 10
SLOW = (MU, CF, CR)
FL, FR, RL, RR = range(4)

# the tolerances of the comparison, per output column: absolute
TOL = {
    'beta_rad': math.radians(0.001),
    'yaw_rate_est_rps': 1e-5,
    'vg_mps': 1e-3,
    'fy_fl_n': 1.0, 'fy_fr_n': 1.0, 'fy_rl_n': 1.0, 'fy_rr_n': 1.0,
    'mu': 1e-3,
    'mu_sd': 1e-3,
    'beta_sd_rad': math.radians(0.001),
    'c_front': 1e-5, 'c_rear': 1e-5,
    'nis': 1e-3,
}


class Vehicle:
    """vehicle_params_defaults (src/core/vehicle.c): the Golf 7-class car."""
    m = 1400.0
    iz = 2200.0
    l1 = 1.030
    l2 = 1.607
    track = 1.535
    h = 0.55
    ratio = 15.0
    c_front = 60000.0
    c_rear = 55000.0
    c_load_sens = 0.5
    relax_len = 0.40
    n = 3.0          # algebraic tyre, shape 3
    drive_fwd = True
    brake_front = 0.70
    roll_front = 0.60
    roll_gradient = 0.070
    roll_freq = 1.8
    roll_damping = 0.5

    def static_load(self, axle):
        return 0.5 * self.m * G * (self.l2 if axle == 0 else self.l1) / (self.l1 + self.l2)


class Tuning:
    """observer_tuning_defaults (src/core/observer.c)."""
    x0_mu = 1.0
    p0_sd = [0.5, 0.05, 0.03, 1.0, 0.15, 0.15, 500.0, 500.0, 500.0, 500.0]
    q_sd = [0.02, 0.02, 0.003, 0.1, 2e-4, 2e-4, 800.0, 800.0, 800.0, 800.0]
    r_sd = [0.05, 0.004, 0.12]
    alpha, beta, kappa = 1.0, 2.0, 0.0
    mu_min, mu_max = 0.1, 1.3
    v_min, v_resume = 3.0, 4.0
    dt_max = 0.1
    lin_util_max = 0.5
    c_min, c_max = 0.6, 1.6
    zero_sd = [0.01, 0.04, 0.2, 0.03]         # yaw rate, steer, ay, ay gain
    zero_q_sd = [2e-5, 1e-4, 1e-3, 1e-4]
    mu_obs_max_sd = 0.075
    mu_gate_nis = 16.27
    mu_used_margin = 0.05


class Inputs:
    """vehicle_inputs_compute_tilt (src/core/vehicle.c): what every sigma
    point shares in one step."""

    def __init__(self, p, steer, ax, ay, tilt, relax_speed, dt):
        l = p.l1 + p.l2
        fz0f, fz0r = p.static_load(0), p.static_load(1)
        ayb = ay - tilt
        dlong = 0.5 * p.m * ax * p.h / l
        dlat_f = p.m * ayb * p.h * p.roll_front / p.track
        dlat_r = p.m * ayb * p.h * (1.0 - p.roll_front) / p.track
        fx_total = p.m * ax
        self.delta = steer / p.ratio
        self.sd, self.cd = math.sin(self.delta), math.cos(self.delta)
        self.td = self.sd / self.cd
        fz = [fz0f - dlong - dlat_f, fz0f - dlong + dlat_f, fz0r + dlong - dlat_r, fz0r + dlong + dlat_r]
        self.fz, self.c, self.inv_fz = [], [], []
        for w in range(4):
            fz0 = fz0f if w < RL else fz0r
            c0 = p.c_front if w < RL else p.c_rear
            f = fz[w] if fz[w] >= 1e-3 else 0.0
            c = c0 * (1.0 + p.c_load_sens * (f / fz0 - 1.0))
            self.fz.append(f)
            self.c.append(max(c, 0.05 * c0))
            self.inv_fz.append(1.0 / f if f > 0.0 else 0.0)
        front = (1.0 if p.drive_fwd else 0.0) if fx_total >= 0.0 else p.brake_front
        fxf, fxr = 0.5 * fx_total * front, 0.5 * fx_total * (1.0 - front)
        self.fx = [fxf, fxf, fxr, fxr]
        self.fx_sq = [f * f for f in self.fx]
        self.bx = 2.0 * fxf * self.cd + 2.0 * fxr
        self.by = 2.0 * fxf * self.sd
        self.bmz = p.l1 * self.by  # the left and right shares are equal: no track term
        self.dt = dt
        self.dt_m = dt / p.m
        self.dt_iz = dt / p.iz
        a = max(relax_speed, 0.0) * dt / p.relax_len
        self.keep = math.exp(-a)
        self.mean = (1.0 - self.keep) / a if a > 1e-3 else 1.0 - 0.5 * a + a * a / 6.0


def grip(inp, w, mu, inv_mu):
    """vehicle_model_grip: the friction ellipse's share, the grip mu Fz and
    1 / (mu Fz)."""
    inv = inv_mu * inp.inv_fz[w]
    share2 = inp.fx_sq[w] * inv * inv
    e = 1.0
    if share2 > 1e-4:
        e = math.sqrt(max(1.0 - share2, 0.09))
    return e, mu * inp.fz[w], inv


def tyre(c, ta, g, ig):
    """The algebraic curve, n = 3: c tan a / (1 + u^3)^(1/3)."""
    lin = c * ta
    mag = abs(lin)
    if not g > 0.0:
        return 0.0
    if mag <= g:
        u = mag * ig
        return lin * (1.0 + u * u * u) ** (-1.0 / 3.0)
    w = g / mag
    out = g * (1.0 + w * w * w) ** (-1.0 / 3.0)
    return out if lin > 0 else -out


def tan_alpha(p, inp, vx, vy, r):
    """vehicle_model_tan_alpha: exact, track included."""
    her = 0.5 * p.track * r
    td = inp.td
    ul, ur = vx - her, vx + her
    wf, wr = vy + p.l1 * r, vy - p.l2 * r
    return ((td * ul - wf) / max(ul + td * wf, 0.1), (td * ur - wf) / max(ur + td * wf, 0.1),
            -wr / max(ul, 0.1), -wr / max(ur, 0.1))


class LearnLine:
    """learn_line (src/core/learn.c): z = a + b x by a two-parameter Kalman
    filter with a random walk, bounds and a 5-sd gate."""

    def __init__(self, th, sd, q, r_sd, lo, hi):
        self.a, self.b = th
        self.p00, self.p01, self.p11 = sd[0] ** 2, 0.0, sd[1] ** 2
        self.q = (q[0] ** 2, q[1] ** 2)
        self.r_var = r_sd * r_sd
        self.lo, self.hi = lo, hi

    def sd_a(self):
        return math.sqrt(self.p00)

    def sd_b(self):
        return math.sqrt(self.p11)

    def predict(self, dt):
        v0 = min(self.p00 + self.q[0] * dt, (self.hi[0] - self.lo[0]) ** 2 / 12.0)
        v1 = min(self.p11 + self.q[1] * dt, (self.hi[1] - self.lo[1]) ** 2 / 12.0)
        if self.p00 > 0.0 and self.p11 > 0.0:
            self.p01 *= math.sqrt((v0 / self.p00) * (v1 / self.p11))
        self.p00, self.p11 = v0, v1

    def update(self, x, z, dt, extra_var=0.0):
        nu = z - (self.a + self.b * x)
        ph0 = self.p00 + self.p01 * x
        ph1 = self.p01 + self.p11 * x
        s = ph0 + ph1 * x + self.r_var / dt + extra_var
        if not s > 0.0 or nu * nu > 25.0 * s:
            return
        k0, k1 = ph0 / s, ph1 / s
        n00, n01, n11 = self.p00 - k0 * ph0, self.p01 - k0 * ph1, self.p11 - k1 * ph1
        if not (n00 > 0.0 and n11 > 0.0):
            return
        self.a = min(max(self.a + k0 * nu, self.lo[0]), self.hi[0])
        self.b = min(max(self.b + k1 * nu, self.lo[1]), self.hi[1])
        self.p00, self.p01, self.p11 = n00, n01, n11


class Roll:
    """roll_filter (src/core/roll.c): the second-order roll mode, Tustin."""

    def __init__(self):
        self.phi = self.rate = self.ay_prev = 0.0
        self.primed = False

    def step(self, p, rho, ay, dt):
        if not p.roll_freq > 0.0 or not self.primed:
            self.primed = True
            self.phi = rho * ay / ((1.0 + rho) * G)
            self.rate = 0.0
            self.ay_prev = ay
            return G * self.phi
        w = 2.0 * math.pi * p.roll_freq
        a = w * w * (1.0 + rho)
        b = 2.0 * p.roll_damping * w
        c = w * w * rho / G
        h = 0.5 * dt
        u = h * (ay + self.ay_prev)
        rhs0 = self.phi + h * self.rate
        rhs1 = self.rate * (1.0 - b * h) - a * h * self.phi + c * u
        det = 1.0 + b * h + a * h * h
        self.phi = ((1.0 + b * h) * rhs0 + h * rhs1) / det
        self.rate = (rhs1 - a * h * rhs0) / det
        self.ay_prev = ay
        return G * self.phi


class MuGrid:
    """mugrid (src/core/mugrid.c): mu's posterior on 48 nodes, each axle's
    stiffness, shape and sideslip biases marginalised (numpy over the
    nodes: filterpy has nothing of the kind)."""
    N = 48

    def __init__(self, mu_min, mu_max, mu0, sd0):
        self.mu = mu_min + (mu_max - mu_min) * np.arange(self.N) / (self.N - 1)
        self.inv_mu = 1.0 / self.mu
        self.logp0 = -0.5 * ((self.mu - mu0) / sd0) ** 2
        self.zero_sums()
        self.posterior(np.zeros((2, 3)), 0.0)

    def zero_sums(self):
        self.s_rr = np.zeros((2, self.N))
        self.s_ra = np.zeros((2, self.N, 3))
        self.s_aa = np.zeros((2, self.N, 3, 3))
        self.fade = 1.0

    def decay(self, keep):
        self.fade *= keep
        if self.fade < 1e-30:
            self.zero_sums()

    def candidate(self, smp, w, bias_var, mu_lb):
        """(p, mean, sd) with the samples smp (None: none) at weight w."""
        f = self.fade
        live = (self.mu >= mu_lb)
        live[-1] = True
        ll = self.logp0.copy()
        for a in range(2):
            srr = f * self.s_rr[a]
            sa = f * self.s_ra[a]
            saa = f * self.s_aa[a]
            if smp is not None:
                r, A, v = smp[a]
                iv = w / v
                srr = srr + iv * r * r
                sa = sa + iv * r[:, None] * A
                saa = saa + iv * A[:, :, None] * A[:, None, :]
            act = [k for k in range(3) if bias_var[a][k] > 0.0]
            if not act:
                ll = ll - 0.5 * srr
                continue
            d = np.array([bias_var[a][k] for k in act])
            m = saa[np.ix_(live, act, act)] + np.diag(1.0 / d)
            s = sa[np.ix_(live, act)]
            lm = np.linalg.cholesky(m)
            y = np.linalg.solve(lm, s[:, :, None])[:, :, 0]
            q = srr[live] - np.einsum('ij,ij->i', y, y)
            logdet = np.log(np.prod(d)) + 2.0 * np.log(np.diagonal(lm, axis1=1, axis2=2)).sum(axis=1)
            ll[live] += -0.5 * (q + logdet)
        top = ll[live].max()
        dd = ll - top
        p = np.where(live & (dd > -60.0), np.exp(np.minimum(dd, 0.0)), 0.0)
        p /= p.sum()
        mean = float(p @ self.mu)
        sd = math.sqrt(float(p @ (self.mu - mean) ** 2))
        return p, mean, sd

    def take(self, smp, w, post):
        f = self.fade
        for a in range(2):
            r, A, v = smp[a]
            iv = w / v
            self.s_rr[a] = f * self.s_rr[a] + iv * r * r
            self.s_ra[a] = f * self.s_ra[a] + iv * r[:, None] * A
            self.s_aa[a] = f * self.s_aa[a] + iv * A[:, :, None] * A[:, None, :]
        self.fade = 1.0
        self.p, self.mean, self.sd = post

    def posterior(self, bias_var, mu_lb):
        self.p, self.mean, self.sd = self.candidate(None, 0.0, bias_var, mu_lb)

    def quantile(self, q):
        c = np.cumsum(self.p)
        i = int(np.searchsorted(c >= q, True))
        return float(self.mu[min(i, self.N - 1)])


# the observer's fixed figures (src/core/observer.c)
MU_USED_TAU, MU_PEAK_TAU, STEADY_TAU = 0.1, 20.0, 0.5
STEADY_AY_RATE, STEADY_YAW_ACC, STEADY_STEER_RATE, STEADY_MIN = 0.3, 0.02, 0.05, 1.0
STEADY_AY_DEV, STEADY_YAW_DEV, STEADY_STEER_DEV = 0.5, 0.02, 0.02
LEARN_MIN_VX, STANDSTILL = 8.0, 0.05
STIFF_YAW_KNOWN, STIFF_STEER_KNOWN = 0.006, 0.02
YAW_LINE_MAX_AX, YAW_LINE_MAX_AY = 0.5, 1.0
GRID_PERIOD, GRID_CORR, GRID_MEMORY = 5, 0.5, 2.0
GRID_SHAPE_SHARE, GRID_SHAPE_VAR, GRID_FORCE_SD, GRID_SLIP_SD = 0.03, 0.16, 30.0, 0.005


class Observer:
    """observer_init / observer_step (src/core/observer.c) around filterpy's
    UnscentedKalmanFilter."""

    def __init__(self, mutate=None):
        p, t = self.p, self.t = Vehicle(), Tuning()
        self.mutate = mutate
        fz0f, fz0r = p.static_load(0), p.static_load(1)
        self.scale = np.array([10.0, 1, 1, 1, 1, 1, fz0f, fz0f, fz0r, fz0r])
        self.q_rate = (np.array(t.q_sd) / self.scale) ** 2
        self.gain_nominal = 1.0 + p.roll_gradient
        # the sigma-point set and weights: MerweScaledSigmaPoints is gripd's
        # (x and x +- the columns of the lower factor of (n + lambda) P, the
        # plus points first; wm0 = lambda / (n + lambda), wc0 adds
        # 1 - alpha^2 + beta): ukf_init in src/core/ukf.c
        self.points = MerweScaledSigmaPoints(NX, alpha=t.alpha, beta=t.beta, kappa=t.kappa)
        self.gamma = math.sqrt(t.alpha ** 2 * (NX + t.kappa))
        u = self.ukf = UnscentedKalmanFilter(NX, 3, 0.01, self.hx, self.fx, self.points)
        self.x0 = np.zeros(NX)
        self.x0[VG] = t.v_resume / 10.0
        self.x0[MU], self.x0[CF], self.x0[CR] = t.x0_mu, 1.0, 1.0
        self.p0 = np.diag((np.array(t.p0_sd) / self.scale) ** 2)
        u.x, u.P = self.x0.copy(), self.p0.copy()
        u.Q = np.diag(self.q_rate * 0.01)
        u.R = np.diag(np.array(t.r_sd) ** 2)
        self.lo = np.array([0.0, -5.0, -0.5, t.mu_min, t.c_min, t.c_min, -3, -3, -3, -3])
        self.hi = np.array([12.0, 5.0, 0.5, t.mu_max, t.c_max, t.c_max, 3, 3, 3, 3])
        self.low_speed = True
        self.roll = Roll()
        self.tilt = 0.0
        self.mu_gate = [0.0, t.mu_gate_nis * 10.83 / 16.27, t.mu_gate_nis * 13.82 / 16.27, t.mu_gate_nis]
        self.grid = MuGrid(t.mu_min, t.mu_max, t.x0_mu, t.p0_sd[MU])
        self.grid_elapsed, self.grid_steps, self.grid_gated = 0.0, 0, False
        self.relax_elapsed, self.relax_ss, self.relax_out = 0.0, None, None
        self.capped = self.gated = self.evidence = 0  # what the run exercised
        l = p.l1 + p.l2
        k_us = p.m / l * (p.l2 / (2 * p.c_front) - p.l1 / (2 * p.c_rear)) * p.ratio
        k_sd, k_hi = 0.5 * abs(k_us) + p.ratio * 1e-3, 3.0 * abs(k_us) + p.ratio * 5e-3
        self.zero_yaw = LearnLine((0.0, 0.0), (t.zero_sd[0], 0.003), (t.zero_q_sd[0], 1e-5), 0.003,
                                  (-0.1, -0.02), (0.1, 0.02))
        self.zero_steer = LearnLine((0.0, k_us), (t.zero_sd[1], k_sd), (t.zero_q_sd[1], 1e-4 * p.ratio), 0.01,
                                    (-0.3, -k_hi), (0.3, k_hi))
        self.zero_ay = LearnLine((0.0, self.gain_nominal), (t.zero_sd[2], t.zero_sd[3]),
                                 (t.zero_q_sd[2], t.zero_q_sd[3]), 0.1, (-1.5, 1.0), (1.5, 1.5))
        self.mu_used = self.mu_peak = 0.0
        self.ay_lp = self.ay_rate = self.yaw_lp = self.yaw_acc = self.steer_lp = self.steer_rate = 0.0
        self.steady_s = 0.0
        self.inp = Inputs(p, 0.0, 0.0, 0.0, 0.0, 0.0, 0.01)

    # ---- the model on the scaled state (obs_process, obs_measure) ----

    def fx(self, x, dt):
        p, inp, t = self.p, self.inp, self.t
        v, r, beta = x[VG] * 10.0, x[YAW], x[BETA]
        fy = [x[FFL + w] * self.scale[FFL + w] for w in range(4)]
        mu = min(max(x[MU], t.mu_min), t.mu_max)
        kf = min(max(x[CF], t.c_min), t.c_max)
        kr = min(max(x[CR], t.c_min), t.c_max)
        s, c = math.sin(beta), math.cos(beta)
        ta = tan_alpha(p, inp, v * c, v * s, r)
        inv_mu = 1.0 / mu
        fmean, fnew = [], []
        for w in range(4):
            e, g, ig = grip(inp, w, mu, inv_mu)
            fss = e * tyre((kf if w < RL else kr) * inp.c[w], ta[w], g, ig)
            d = fy[w] - fss
            fmean.append(fss + d * inp.mean)
            fnew.append(fss + d * inp.keep)
        # vehicle_model_body_forces, then (M1)-(M3) with the step's mean yaw rate
        ff = fmean[FL] + fmean[FR]
        fr_ = fmean[RL] + fmean[RR]
        bx = inp.bx - ff * inp.sd
        by = inp.by + ff * inp.cd + fr_
        mz = inp.bmz + p.l1 * ff * inp.cd - p.l2 * fr_ + 0.5 * p.track * (fmean[FL] - fmean[FR]) * inp.sd
        r_new = r + inp.dt_iz * mz
        if self.mutate == 'yaw-sign':
            r_new = r - inp.dt_iz * mz
        out = np.empty(NX)
        out[VG] = (v + inp.dt_m * (bx * c + by * s)) / 10.0
        out[BETA] = beta + inp.dt_m * (by * c - bx * s) / max(v, 0.5) - inp.dt * 0.5 * (r + r_new)
        out[YAW] = r_new
        for w in range(4):
            out[FFL + w] = fnew[w] / self.scale[FFL + w]
        out[MU], out[CF], out[CR] = x[MU], x[CF], x[CR]
        return out

    def hx(self, x, rows=(0, 1, 2)):
        inp = self.inp
        fy = [x[FFL + w] * self.scale[FFL + w] for w in range(4)]
        z = (x[VG] * 10.0 * math.cos(x[BETA]), x[YAW],
             (inp.by + (fy[FL] + fy[FR]) * inp.cd + fy[RL] + fy[RR]) / self.p.m + self.tilt)
        return np.array([z[i] for i in rows])

    # ---- the step's stages ----

    def vx_from_wheels(self, wheels, mask, yaw, beta, ax):
        """vehicle_vx_from_wheels: each wheel moved to the CG's axis, then the
        robust choice."""
        p, inp = self.p, self.inp
        her = 0.5 * p.track * yaw
        v = []
        for w in range(4):
            if not mask & (1 << w):
                continue
            ws = wheels[w]
            est = (ws - (ws * beta + p.l1 * yaw) * inp.sd) / inp.cd if w < RL else ws
            est += her if w in (FL, RL) else -her
            v.append((est, 0 if w < RL else 1))
        v.sort(key=lambda e: e[0])
        n = len(v)
        if n == 0:
            return None
        if ax < -0.3:
            return 0.5 * (v[-1][0] + v[-2][0]) if n >= 2 else v[-1][0]
        if ax > 0.3:
            und = [e for e, axle in v if axle == (1 if p.drive_fwd else 0)]
            if und:
                return sum(und) / len(und)
            return 0.5 * (v[0][0] + v[1][0]) if n >= 2 else v[0][0]
        return v[n // 2][0] if n & 1 else 0.5 * (v[n // 2 - 1][0] + v[n // 2][0])

    def set_kinematic(self, v, yaw, ay):
        p, u = self.p, self.ukf
        l = p.l1 + p.l2
        may = p.m * ay / self.gain_nominal
        ff = 0.5 * may * p.l2 / l / self.inp.cd
        fr = 0.5 * may * p.l1 / l
        x = u.x.copy()
        x[VG], x[YAW], x[BETA] = v / 10.0, yaw, math.atan(p.l2 * self.inp.td / l)
        x[FFL], x[FFR] = ff / self.scale[FFL], ff / self.scale[FFR]
        x[FRL], x[FRR] = fr / self.scale[FRL], fr / self.scale[FRR]
        u.x = np.clip(x, self.lo, self.hi)
        keep = u.P.copy()
        P = self.p0.copy()
        for i in SLOW:
            for j in SLOW:
                P[i, j] = keep[i, j]
        u.P = P

    def mu_to_ukf(self):
        u, g = self.ukf, self.grid
        v_old = u.P[MU, MU]
        lb = max(self.mu_used / G - self.t.mu_used_margin, self.t.mu_min)
        room = max((g.mean - lb) / self.gamma, 0.0)
        v_new = max(min(g.sd * g.sd, room * room), 1e-8)
        if v_old > 0.0:
            k = math.sqrt(v_new / v_old)
            u.P[MU, :] *= k
            u.P[:, MU] *= k
        u.P[MU, MU] = v_new
        u.x[MU] = g.mean

    def grid_time(self, dt):
        self.grid_elapsed += dt
        self.relax_elapsed += dt
        self.grid_steps += 1
        self.grid.decay(1.0 + (1.0 if self.mutate == 'forget-sign' else -1.0) * dt / (GRID_MEMORY + dt))

    def grid_bias_var(self):
        u = self.ukf
        vb = max(u.P[BETA, BETA], GRID_SLIP_SD ** 2)
        return [[u.P[CF, CF] / u.x[CF] ** 2, GRID_SHAPE_VAR, vb],
                [u.P[CR, CR] / u.x[CR] ** 2, GRID_SHAPE_VAR, vb]]

    def grid_relax(self, smp, v):
        """grid_relax: every node's curve and regressors relaxed as the
        tyre relaxes, a first-order hold over the span since the last
        evidence; steady state again after a gap of more than 0.5 s."""
        t, self.relax_elapsed = self.relax_elapsed, 0.0
        now = [(f, A) for _, f, A, _ in smp]
        if self.relax_ss is None or t > 0.5 or t <= 0.0 or v <= 0.0:
            out = now
        else:
            a = v * t / self.p.relax_len
            keep = math.exp(-a)
            c1 = 1.0 - (1.0 - keep) / a if a > 1e-6 else a / 2.0
            c0 = 1.0 - keep - c1
            out = [(keep * yf + c0 * sf + c1 * f, keep * yA + c0 * sA + c1 * A)
                   for (yf, yA), (sf, sA), (f, A) in zip(self.relax_out, self.relax_ss, now)]
        self.relax_ss, self.relax_out = now, out
        return [(f_est - f, A, var) for (f_est, _, _, var), (f, A) in zip(smp, out)]

    def grid_evidence(self, elapsed, mu_lb):
        """grid_evidence: each axle's estimated force against the curve at
        every node, at the updated state's slip, the learned stiffness."""
        u, p, inp, g = self.ukf, self.p, self.inp, self.grid
        v = u.x[VG] * 10.0
        s, c = math.sin(u.x[BETA]), math.cos(u.x[BETA])
        ta = tan_alpha(p, inp, v * c, v * s, u.x[YAW])
        weight = min(elapsed / GRID_CORR, 1.0)
        smp = []
        for axle in range(2):
            w0 = FL if axle == 0 else RL
            s0 = FFL + w0
            sc = self.scale[s0]
            k = u.x[CF if axle == 0 else CR]
            f_est = (u.x[s0] + u.x[s0 + 1]) * sc
            var = ((u.P[s0, s0] + u.P[s0 + 1, s0 + 1] + 2.0 * u.P[s0, s0 + 1]) * sc * sc +
                   GRID_FORCE_SD ** 2 + (GRID_SHAPE_SHARE * f_est) ** 2)
            f = np.zeros(g.N)
            slope = np.zeros(g.N)
            fk = np.zeros(g.N)
            fl = 0.0
            for w in (w0, w0 + 1):
                # vehicle_model_grip and vehicle_model_tyre_slope at every node
                inv = g.inv_mu * inp.inv_fz[w]
                share2 = inp.fx_sq[w] * inv * inv
                e = np.where(share2 > 1e-4, np.sqrt(np.maximum(1.0 - share2, 0.09)), 1.0)
                gr = g.mu * inp.fz[w]
                cw = k * inp.c[w]
                lin = cw * ta[w]
                mag = abs(lin)
                uu = mag * inv
                fw = np.where(mag <= gr, lin * (1.0 + uu ** 3) ** (-1.0 / 3.0),
                              np.sign(lin) * gr * (1.0 + (gr / max(mag, 1e-300)) ** 3) ** (-1.0 / 3.0))
                y = fw / lin if lin != 0.0 else np.ones(g.N)
                sl = np.where(mag < 1e-9 * gr, cw, cw * y ** 4)
                f += e * fw
                slope += e * sl
                fk += e * sl * ta[w]
                fl += cw * ta[w]
            A = np.stack([fk, fl - f, slope], axis=1)
            smp.append((f_est, f, A, var))
        smp = self.grid_relax(smp, v)
        bias = self.grid_bias_var()
        for tries in range(8):
            post = g.candidate(smp, weight, bias, mu_lb)
            move = abs(post[1] - g.mean)
            if move <= g.sd:
                g.take(smp, weight, post)
                return
            weight *= g.sd / move if tries == 0 else 0.5
            if tries == 0:
                self.capped += 1
        g.posterior(bias, mu_lb)

    def step(self, s):
        """observer_step: returns the estimates as a dict of the dump's
        column names."""
        p, t, u = self.p, self.t, self.ukf
        dt = s['dt_s']
        mask = int(s['valid_mask'])
        have_ax, have_ay, have_yaw = bool(mask & 64), bool(mask & 128), bool(mask & 32)
        wheel_mask = (mask >> 1) & 15
        wheels = [s['wheel_fl_mps'], s['wheel_fr_mps'], s['wheel_rl_mps'], s['wheel_rr_mps']]
        ax = s['ax_mps2'] if have_ax else 0.0
        ay = s['ay_mps2'] - self.zero_ay.a if have_ay else 0.0
        yaw = s['yaw_rate_rps'] - self.zero_yaw.a if have_yaw else 0.0
        steer = s['steer_wheel_rad'] - self.zero_steer.a
        # model_inputs
        if have_ay:
            rho = max(self.zero_ay.b - 1.0, 0.0)
            self.tilt = self.roll.step(p, rho, ay, dt)
        self.inp = Inputs(p, steer, ax, ay, self.tilt if have_ay else 0.0, u.x[VG] * 10.0, dt)
        vx = self.vx_from_wheels(wheels, wheel_mask, yaw, u.x[BETA], ax)
        have_vx = vx is not None
        # friction_in_use
        ayb = ay - self.tilt if have_ay else 0.0
        k = dt / (MU_USED_TAU + dt)
        self.mu_used += k * (math.sqrt(ax * ax + ayb * ayb) - self.mu_used)
        self.mu_peak -= self.mu_peak * dt / MU_PEAK_TAU
        self.mu_peak = max(self.mu_peak, self.mu_used / G)
        k = dt / (STEADY_TAU + dt)
        pa, pr, ps = self.ay_lp, self.yaw_lp, self.steer_lp
        self.ay_lp += k * (ayb - self.ay_lp)
        self.ay_rate += k * ((self.ay_lp - pa) / dt - self.ay_rate)
        self.yaw_lp += k * (yaw - self.yaw_lp)
        self.yaw_acc += k * ((self.yaw_lp - pr) / dt - self.yaw_acc)
        self.steer_lp += k * (steer - self.steer_lp)
        self.steer_rate += k * ((self.steer_lp - ps) / dt - self.steer_rate)
        if (have_ay and have_yaw and abs(self.ay_rate) < STEADY_AY_RATE and abs(self.yaw_acc) < STEADY_YAW_ACC
                and abs(self.steer_rate) < STEADY_STEER_RATE and abs(ayb - self.ay_lp) < STEADY_AY_DEV
                and abs(yaw - self.yaw_lp) < STEADY_YAW_DEV and abs(steer - self.steer_lp) < STEADY_STEER_DEV):
            self.steady_s += dt
        else:
            self.steady_s = 0.0
        mu_low = max(self.grid.quantile(0.05), self.mu_peak, t.mu_min)
        self.learn_zeros(s, have_yaw, have_ay, wheel_mask, vx, t.lin_util_max * mu_low * G, dt)
        # low_speed_hold (only the start: gripd-bench's car never slows)
        v_ref = vx if have_vx else u.x[VG] * 10.0
        if not self.low_speed and v_ref < t.v_min:
            self.low_speed = True
        if self.low_speed:
            if not have_vx or v_ref <= t.v_resume:
                raise NotImplementedError('the low-speed hold: not on gripd-bench\'s run')
            self.set_kinematic(v_ref, yaw, ay)
            self.low_speed = False
        # predict
        self.grid_time(dt)
        self.mu_to_ukf()
        u.Q = np.diag(self.q_rate * dt)
        slow = u.x[list(SLOW)].copy()
        u.predict(dt=dt)
        u.x = np.clip(u.x, self.lo, self.hi)
        u.x[list(SLOW)] = slow
        # update
        rows = tuple(i for i, have in enumerate((have_vx, have_yaw, have_ay)) if have)
        z = np.array([vx if have_vx else 0.0, yaw, ay])[list(rows)]
        R = np.diag([t.r_sd[0] ** 2, t.r_sd[1] ** 2 + self.zero_yaw.p00,
                     t.r_sd[2] ** 2 + self.zero_ay.p00 + (self.zero_ay.sd_b() * (ay - self.tilt)) ** 2])
        R = R[np.ix_(rows, rows)]
        learning = (vx is not None and vx > LEARN_MIN_VX and self.steady_s < STEADY_MIN and
                    self.zero_yaw.sd_a() <= STIFF_YAW_KNOWN and self.zero_steer.sd_a() <= STIFF_STEER_KNOWN and
                    all(abs(u.x[FFL + w] * self.scale[FFL + w]) <= t.lin_util_max * mu_low * self.inp.fz[w]
                        for w in range(4)))
        hold = [MU] if learning else [MU, CF, CR]
        gated, nis, updated = False, 0.0, False
        if rows:
            nis = self.ukf_update(z, R, rows, hold, self.mu_gate[len(rows)])
            if nis is None:
                gated = True
                self.gated += 1
                nis = self.ukf_update(z, R, rows, [MU, CF, CR], 0.0)
            updated = True
        # grid_update
        floor = self.mu_used / G - t.mu_used_margin
        if gated:
            self.grid_gated = True
        if updated and self.grid_steps >= GRID_PERIOD:
            if not self.grid_gated:
                self.evidence += 1
                self.grid_evidence(self.grid_elapsed, floor)
            else:
                self.grid.posterior(self.grid_bias_var(), floor)
            self.grid_elapsed, self.grid_steps, self.grid_gated = 0.0, 0, False
        u.x[MU] = self.grid.mean
        # fill_output
        sd = np.sqrt(np.maximum(np.diag(u.P), 0.0)) * self.scale
        return {
            'vg_mps': u.x[VG] * 10.0, 'yaw_rate_est_rps': u.x[YAW], 'beta_rad': u.x[BETA],
            'fy_fl_n': u.x[FFL] * self.scale[FFL], 'fy_fr_n': u.x[FFR] * self.scale[FFR],
            'fy_rl_n': u.x[FRL] * self.scale[FRL], 'fy_rr_n': u.x[FRR] * self.scale[FRR],
            'mu': self.grid.mean, 'mu_sd': self.grid.sd, 'beta_sd_rad': sd[BETA],
            'c_front': u.x[CF], 'c_rear': u.x[CR], 'nis': nis,
        }

    def ukf_update(self, z, R, rows, hold, gate):
        """ukf_update with consider states (Schmidt: the held states' means and
        their block of P stay, their cross terms are updated) and a NIS gate
        (None when the gate refuses: nothing changed).  The sigma points are
        redrawn from the predicted mean and covariance, as gripd does
        (filterpy would reuse the predict's, drawn before the slow states'
        means were put back)."""
        u = self.ukf
        x0, p0 = u.x.copy(), u.P.copy()
        u.sigmas_f = self.points.sigma_points(u.x, u.P)
        u.update(z, R=R, hx=self.hx, rows=rows)
        nis = float(u.y @ u.SI @ u.y)
        if gate > 0.0 and not nis <= gate:
            u.x, u.P = x0, p0
            return None
        u.x[hold] = x0[hold]
        u.P[np.ix_(hold, hold)] = p0[np.ix_(hold, hold)]
        u.x = np.clip(u.x, self.lo, self.hi)
        return nis

    def learn_zeros(self, s, have_yaw, have_ay, wheel_mask, vx, ay_lin, dt):
        """learn_zeros: the yaw-rate, steering and ay zeros from the kinematic
        relations."""
        p = self.p
        yaw, ay = s['yaw_rate_rps'], s['ay_mps2']
        yaw_c = yaw - self.zero_yaw.a
        sd_b = self.zero_yaw.sd_a()
        for line in (self.zero_yaw, self.zero_steer, self.zero_ay):
            line.predict(dt)
        wheels = [s['wheel_fl_mps'], s['wheel_fr_mps'], s['wheel_rl_mps'], s['wheel_rr_mps']]
        standing = wheel_mask == 15 and all(abs(w) < STANDSTILL for w in wheels)
        if have_yaw and standing:
            self.zero_yaw.update(0.0, yaw, dt)
        elif (have_yaw and not self.low_speed and vx > LEARN_MIN_VX and wheel_mask & 4 and wheel_mask & 8 and
              abs(s['ax_mps2']) < YAW_LINE_MAX_AX and abs(yaw) < 0.15 and (not have_ay or abs(ay) < YAW_LINE_MAX_AY)):
            self.zero_yaw.update(vx, yaw - (wheels[RR] - wheels[RL]) / p.track, dt)
        if (not have_yaw or not have_ay or self.low_speed or vx < LEARN_MIN_VX or self.steady_s < STEADY_MIN or
                abs(s['ax_mps2']) > 2.0 or sd_b > STIFF_YAW_KNOWN):
            return
        self.zero_ay.update(vx * yaw_c, ay, dt, (self.zero_ay.b * vx * sd_b) ** 2)
        ay_body = (ay - self.zero_ay.a) / self.zero_ay.b
        l = p.l1 + p.l2
        e = p.ratio * l * sd_b / vx
        if abs(ay_body) < ay_lin:
            self.zero_steer.update(ay_body, s['steer_wheel_rad'] - p.ratio * l * yaw_c / vx, dt, e * e)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('dump', help="gripd-bench-dump's CSV")
    ap.add_argument('--mutate', choices=['yaw-sign', 'forget-sign'],
                    help='break the twin on purpose, to show that the check fails: the sign of the '
                    'yaw moment in the process model, or of the grid\'s forgetting (evidence grows instead of fading)')
    ap.add_argument('--quiet', action='store_true', help='print only the summary lines')
    args = ap.parse_args()
    with open(args.dump, newline='') as f:
        rows = [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]
    if not rows:
        print('bench_filterpy: no steps in %s' % args.dump, file=sys.stderr)
        return 2
    obs = Observer(args.mutate)
    times, worst = [], {k: (0.0, -1) for k in TOL}
    bad = None
    for k, r in enumerate(rows):
        if r['rc'] != 0:
            print('bench_filterpy: gripd refused step %d: not modelled here' % k, file=sys.stderr)
            return 1
        t0 = time.perf_counter()
        out = obs.step(r)
        times.append(time.perf_counter() - t0)
        for col, tol in TOL.items():
            d = abs(out[col] - r[col])
            if not d <= worst[col][0]:
                worst[col] = (d, k)
            if bad is None and not d <= tol:
                bad = (k, col, out[col], r[col], tol)
    times.sort()
    med = times[len(times) // 2] * 1e6
    if not args.quiet:
        print('bench_filterpy: filterpy %s, numpy %s; %d steps' % (
            sys.modules['filterpy'].__version__, np.__version__, len(rows)))
        print('  exercised: %d grid evidence periods, %d of them capped; %d updates gated' % (
            obs.evidence, obs.capped, obs.gated))
        for col, tol in TOL.items():
            print('  %-16s worst |filterpy - gripd| %.3g at step %d (tolerance %.3g)' % (
                col, worst[col][0], worst[col][1], tol))
    if bad is not None:
        k, col, a, b, tol = bad
        print('bench_filterpy: DISAGREE at step %d: %s filterpy %.9g, gripd %.9g (tolerance %.3g)' %
              (k, col, a, b, tol))
        return 1
    print('bench_filterpy: agree on all %d steps (beta within %.2g deg, Fy within %.2g N, mu within %.2g, mu sd within %.2g)' % (
        len(rows), math.degrees(max(worst['beta_rad'][0], 0)), max(worst[c][0] for c in ('fy_fl_n', 'fy_fr_n', 'fy_rl_n', 'fy_rr_n')),
        worst['mu'][0], worst['mu_sd'][0]))
    print('bench_filterpy: median %.1f us per step (%d steps, time.perf_counter)' % (med, len(rows)))
    return 0


if __name__ == '__main__':
    sys.exit(main())
