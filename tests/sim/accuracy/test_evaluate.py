#!/usr/bin/env python3
"""Unit tests of the evaluation's own arithmetic (tests/sim/accuracy/evaluate.py):
the figures in docs/accuracy/report.md are only as good as these."""
import os
import sys
import tempfile
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import evaluate as E  # noqa: E402


def series(ts, est, true, obs=None):
    n = len(ts)
    return {"t": list(ts), "mu_est": list(est), "mu_true": list(true),
            "obs": list(obs) if obs is not None else [1] * n}


class TestEvaluate(unittest.TestCase):
    def test_ts_us_exact(self):
        self.assertEqual(E.ts_us("1767225600.002000"), 1767225600002000)
        self.assertEqual(E.ts_us("1767225600.5"), 1767225600500000)
        self.assertEqual(E.ts_us("12"), 12000000)

    def test_rmse_max_window(self):
        d = {"t": [0.0, 0.5, 1.0, 1.5], "beta_est": [1.0, 1.0, 3.0, -1.0],
             "beta_true": [0.0, 0.0, 0.0, 0.0]}
        r, m = E.rmse_max(d, "beta")
        self.assertAlmostEqual(r, (12 / 4) ** 0.5)
        self.assertEqual(m, 3.0)
        r, m = E.rmse_max(d, "beta", 1.0)  # from t = 1 s on
        self.assertAlmostEqual(r, (10 / 2) ** 0.5)
        self.assertEqual(m, 3.0)

    def test_chi2_band_matches_estimation_md(self):
        # estimation.md: mean NIS over 1000 steps, m = 3: [2.850, 3.154];
        # m = 4: [3.827, 4.177]
        for m, lo, hi in ((3, 2.850, 3.154), (4, 3.827, 4.177)):
            self.assertAlmostEqual(E.chi2_band(1000 * m, 0.025) / 1000, lo, delta=0.002)
            self.assertAlmostEqual(E.chi2_band(1000 * m, 0.975) / 1000, hi, delta=0.002)

    def test_mu_times_spike_does_not_count(self):
        ts = [i * 0.01 for i in range(600)]
        true = [1.0] * 600
        # a spike through the band at 0.1 s, then 0.85 until 3 s, then 0.95
        est = [0.8] * 600
        for i in range(10, 15):
            est[i] = 1.0
        for i in range(15, 300):
            est[i] = 0.85
        for i in range(300, 600):
            est[i] = 0.95
        reached, held = E.mu_times(series(ts, est, true), 0.0)
        self.assertAlmostEqual(reached, 3.0)
        self.assertAlmostEqual(held, 3.0)

    def test_mu_times_prior_right_needs_observable(self):
        ts = [i * 0.01 for i in range(400)]
        obs = [0] * 200 + [1] * 200
        reached, held = E.mu_times(series(ts, [0.8] * 400, [0.8] * 400, obs), 0.0)
        self.assertAlmostEqual(reached, 2.0)  # counted from the first observable step
        self.assertAlmostEqual(held, 2.0)

    def test_mu_times_reached_not_held(self):
        ts = [i * 0.01 for i in range(500)]
        est = [1.0] * 300 + [1.2] * 200
        reached, held = E.mu_times(series(ts, est, [1.0] * 500), 0.5)
        self.assertAlmostEqual(reached, 0.0)
        self.assertIsNone(held)
        self.assertEqual(E.held_verdict(reached, held, 3.0), "reached")
        self.assertIs(E.held_verdict(None, None, 3.0), False)
        self.assertIs(E.held_verdict(0.2, 0.4, 3.0), True)
        self.assertIs(E.held_verdict(4.0, 4.0, 3.0), False)

    def test_mu_times_until_step(self):
        ts = [i * 0.01 for i in range(600)]
        true = [1.0] * 300 + [0.5] * 300
        est = [0.7] * 300 + [0.55] * 300  # never near 1.0 before the step at 3 s
        reached, held = E.mu_times(series(ts, est, true), 0.0, 3.0)
        self.assertIsNone(reached)
        self.assertIsNone(held)
        self.assertAlmostEqual(E.mu_step_time({"t": ts, "mu_true": true}), 3.0)

    def test_make_config_overrides(self):
        with tempfile.TemporaryDirectory() as tmp:
            base = os.path.join(tmp, "base.conf")
            nom = os.path.join(tmp, "nom.conf")
            out = os.path.join(tmp, "out.conf")
            with open(base, "w") as f:
                f.write("[Estimator]\nTrigger=X\n")
            with open(nom, "w") as f:
                f.write("# c\n[Vehicle]\n# truth: 1\nMass=1550\nL1=1.12\n")
            E.make_config(base, nom, {"Vehicle.Mass": "1705", "Tuning.SigmaAlpha": "1e-3"}, out)
            with open(out) as f:
                text = f.read()
            self.assertIn("[Estimator]\nTrigger=X\n", text)
            self.assertIn("[Vehicle]\nMass=1705\nL1=1.12\n", text)
            self.assertIn("[Tuning]\nSigmaAlpha=1e-3\n", text)
            self.assertNotIn("Mass=1550", text)

    def test_shading_runs(self):
        t = [0.0, 1.0, 2.0, 3.0, 4.0]
        self.assertEqual(E.runs(t, [0, 1, 1, 0, 1]), [(1.0, 3.0), (4.0, 4.0)])
        self.assertEqual(E.runs(t, [1, 1, 1, 1, 1]), [(0.0, 4.0)])
        self.assertEqual(E.runs(t, [0] * 5), [])

    def test_mu_axis_holds_the_whole_band(self):
        n = 300
        d = {"t": [i * 0.01 for i in range(n)], "mu_true": [1.0] * n,
             "mu_est": [1.2] * n, "mu_sd": [0.15] * n}
        lo, hi = E.y_range(d, "mu")
        self.assertLessEqual(lo, 0.0)
        self.assertGreaterEqual(hi, 1.5)  # 1.2 + 2 x 0.15, not clipped at 1.4
        d["mu_est"], d["mu_sd"] = [0.2] * n, [0.2] * n
        self.assertLessEqual(E.y_range(d, "mu")[0], -0.2)

    def test_force_axis_follows_the_curves_not_the_start(self):
        n = 300
        d = {"t": [i * 0.01 for i in range(n)], "fy11_true": [1000.0] * n,
             "fy11_est": [1000.0] * n, "fy11_sd": [5000.0] * 100 + [50.0] * 200}
        lo, hi = E.y_range(d, "fy11")
        self.assertGreater(lo, 0.0)      # the start's wide band does not set the range
        self.assertLess(hi, 2000.0)
        self.assertLessEqual(lo, 900.0)  # the band after 1 s does
        self.assertGreaterEqual(hi, 1100.0)

    def test_headline_against_table_one_and_targets(self):
        m = {q + "_rmse": 0.0 for q in E.QUANTS}
        m.update({"beta_rmse": 0.1, "fy11_rmse": 300.0, "mu_rmse": 0.05, "mu_rmse_exc": 0.04,
                  "t_excite": 4.4, "obs_share": 0.5, "nonfinite": 0, "beta_max_all": 0.2,
                  "mu_first": 1.0, "mu_settle": 1.0})
        text = "\n".join(E.headline_md({"chicane60": m}, ["chicane60"]))
        self.assertIn("| β (deg) | 0.100 | 0.961 | ≤ 0.3 | met |", text)
        self.assertIn("| Fy11 (N) | 300 | 295 | ≤ 250 | **missed** |", text)
        self.assertIn("| μ | 0.050 | 0.070 | ≤ 0.07 | met |", text)
        self.assertIn("| chicane60 | 0.100 | 75 | 0.040 | 50 % | 8 of 9; missed: Fy11 RMSE", text)


if __name__ == "__main__":
    unittest.main(verbosity=2)
