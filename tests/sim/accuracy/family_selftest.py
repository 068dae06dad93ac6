#!/usr/bin/env python3
"""family.py's own arithmetic, without gripd: the cars are reproducible and
inside their documented ranges, the user's errors inside theirs, the
effective stiffness is the truth tyre's static slope, the percentiles and
the learned-parameter comparison are right."""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import family as fam  # noqa: E402

G = fam.G


def check(cond, what):
    if not cond:
        print("FAIL", what)
        sys.exit(1)


def main():
    a = [fam.draw_car(11, i) for i in range(40)]
    b = [fam.draw_car(11, i) for i in range(40)]
    check(a == b, "same seed, same cars")
    check(fam.draw_car(12, 0) != a[0], "another seed, another car")
    rng = {k: (lo, hi) for k, lo, hi, _, _ in fam.DISTRIBUTIONS}
    err = {k: e for k, e, _ in fam.USER_ERRORS}
    for c in a:
        for k, (lo, hi) in rng.items():
            check(lo <= c["draw"][k] <= hi, "car %d %s in range" % (c["index"], k))
        t = c["truth"]
        v = t["vehicle"]
        m = v["mass_kg"]
        L = v["cg_to_front_m"] + v["cg_to_rear_m"]
        check(1500 * 0.8 <= v["yaw_inertia_kgm2"] <= 4300 * 1.1, "yaw inertia plausible")
        fz_f = m * G * v["cg_to_rear_m"] / L / 2
        fz_r = m * G * v["cg_to_front_m"] / L / 2
        cf = fam.effective_stiffness(t["tyre_front"], fz_f)
        cr = fam.effective_stiffness(t["tyre_rear"], fz_r)
        check(abs(cf / c["c_eff_front"] - 1) < 1e-9, "front effective stiffness is the static slope")
        check(abs(cr / c["c_eff_rear"] - 1) < 1e-9, "rear effective stiffness is the static slope")
        check(30e3 < cf < 110e3 and 30e3 < cr < 110e3, "stiffness per tyre plausible")
        u = c["user"]
        for key, truth in (("CorneringStiffnessFront", cf), ("CorneringStiffnessRear", cr),
                           ("Mass", m), ("YawInertia", v["yaw_inertia_kgm2"]),
                           ("CGHeight", v["cg_height_m"]),
                           ("RelaxationLength", t["tyre_front"]["relax_len_m"]),
                           ("RollGradient",
                            math.radians(t["suspension"]["roll_gradient_deg_per_g"]))):
            e = float(u["Vehicle." + key]) / truth - 1
            check(abs(e) <= err[key] + 2e-3, "car %d user %s error %.3f" % (c["index"], key, e))
        check(abs(float(u["Vehicle.L1"]) + float(u["Vehicle.L2"]) - L) < 2e-3, "wheelbase known")
        for k, lim in fam.SENSOR_OFFSETS:
            check(abs(c["sensors"][k]) <= lim, "sensor offset %s" % k)
        check(fam.WARMUP_S[0] <= c["warmup_s"] <= fam.WARMUP_S[1], "warm-up length")
    # the user's errors do use their range
    e = [float(c["user"]["Vehicle.CorneringStiffnessFront"]) / c["c_eff_front"] - 1 for c in a]
    check(min(e) < -0.10 and max(e) > 0.10, "stiffness errors spread over +-15 %")
    # percentiles
    check(fam.percentile([1, 2, 3, 4, 5], 0.5) == 3, "median")
    check(abs(fam.percentile(list(range(11)), 0.9) - 9.0) < 1e-12, "p90")
    check(math.isinf(fam.percentile([1, 2, math.inf], 0.9)), "never stays never")
    # learned against truth: a scale of the configured value
    c = a[0]
    conf = float(c["user"]["Vehicle.CorneringStiffnessFront"])
    le = fam.learned_errors(c, {"c_front": c["c_eff_front"] / conf,
                                "yaw_zero": c["sensors"]["yaw_rate_offset_degps"] + 0.02}, c["user"])
    check(abs(le["c_front_err"]) < 1e-9, "learned stiffness exactly right")
    check(abs(le["yaw_zero_err"] - 0.02) < 1e-9, "yaw zero 0.02 off")
    print("family_selftest: %d cars reproducible and in range; metrics ok" % len(a))
    return 0


if __name__ == "__main__":
    sys.exit(main())
