#!/usr/bin/env python3
"""Unit tests of experiments/results.py's pure parts (ctest unit_results_py)."""
import math
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import results  # noqa: E402


class Derived(unittest.TestCase):
    def setUp(self):
        self.t = [i * 0.001 for i in range(20001)]

    def test_period_and_decay_of_a_damped_oscillation(self):
        y = [0.4 + 0.3 * math.exp(-ti / 7.0) * math.cos(2 * math.pi * ti / 2.24) for ti in self.t]
        self.assertAlmostEqual(results.mean_period(self.t, y), 2.24, delta=0.005)
        # The final value is the mean of the last tenth, so the fit is a few per cent off.
        self.assertAlmostEqual(results.decay_tau(self.t, y), 7.0, delta=0.5)

    def test_no_decay_no_time_constant(self):
        y = [math.sin(ti) for ti in self.t]
        self.assertEqual(results.decay_tau(self.t, [1.0] * len(self.t)), 0.0)
        self.assertGreaterEqual(results.decay_tau(self.t, y), 0.0)

    def test_window_refuses_an_unknown_column_and_an_empty_window(self):
        columns = {"t_s": ["0", "1"], "y_true_el": ["0", "1"]}
        with self.assertRaises(SystemExit):
            results.window(columns, "y_true_az", 0, 1)
        with self.assertRaises(SystemExit):
            results.window(columns, "y_true_el", 5, 6)


class Levels(unittest.TestCase):
    def test_a_level_from_the_runs_metrics(self):
        import tempfile
        with tempfile.NamedTemporaryFile("w", suffix=".csv", delete=False) as f:
            f.write("t_s,y_true_el\n" + "".join(f"{i * 0.01:.2f},{-0.1 * i}\n" for i in range(30)))
        metrics = {"envelope": {"el": {"min": -1.44226, "max": 0.87}, "az": {"min": None, "max": None}}}
        spec = {"out_s": {"kind": "t_first_below", "column": "y_true_el", "value_from": "envelope.el.min"}}
        self.assertAlmostEqual(results.derived_figures(spec, f.name, metrics)["derived.out_s"], 0.15)
        with self.assertRaises(SystemExit):  # an unbounded side is no level
            results.derived_figures({"x": dict(spec["out_s"], value_from="envelope.az.min")}, f.name, metrics)
        os.unlink(f.name)

    def test_design_tolerances(self):
        self.assertAlmostEqual(results.tolerance_for("local_models.0.gamma_opt", 2.0, 0, "design")[0], 0.002)
        self.assertEqual(results.tolerance_for("local_models.0.step_settling_s.0", 18.8, 0, "design")[0], 0.2)


class Figures(unittest.TestCase):
    def test_flatten_keeps_results_and_drops_inputs(self):
        m = {"axes": {"el": {"rise_s": 1.5, "input": "main"}}, "disturbances": [{"t_s": 27, "value": 0.02, "peak_error": {"roll": 0.1}}],
             "controllers": [{"t_s": 0, "cycle": 1, "controller": "lqg"}]}
        self.assertEqual(results.flatten(m), {"axes.el.rise_s": 1.5, "disturbances.0.peak_error.roll": 0.1,
                                              "controllers.0.t_s": 0, "controllers.0.controller": "lqg"})

    def test_tolerances_by_kind(self):
        self.assertEqual(results.tolerance_for("cycles", 30001, 0.001)[0], 0)
        self.assertEqual(results.tolerance_for("axes.el.settling_s", 13.1, 0.001)[0], 0.131)
        self.assertEqual(results.tolerance_for("axes.el.settling_s", 0.05, 0.01)[0], 0.02)
        self.assertEqual(results.tolerance_for("axes.el.overshoot", 0.078, 0.001)[0], 0.005)
        self.assertEqual(results.tolerance_for("controllers.0.controller", "lqg", 0.001)[0], 0)
        for path in ("inputs.main.final", "derived.el_dip_rad", "axes.az.iae", "derived.x_period_s"):
            tol, why = results.tolerance_for(path, 1.0, 0.001)
            self.assertGreater(tol, 0)
            self.assertTrue(why)

    def test_compare_finds_what_moved_and_what_is_missing(self):
        e = {"figures": {"a": {"value": 1.0, "tolerance": 0.1}, "b": {"value": 2.0, "tolerance": 0.1},
                         "c": {"value": 3.0, "tolerance": 0.1}, "d": {"value": "lqg", "tolerance": 0}}}
        rows = {r[0]: r[4] for r in results.compare(e, {"a": 1.1, "b": 2.2, "d": "pid"})}
        self.assertEqual(rows, {"a": True, "b": False, "c": False, "d": False})
        self.assertFalse(results.compare({"figures": {"a": {"value": 1.0, "tolerance": 1}}}, {"a": float("nan")})[0][4])


class Page(unittest.TestCase):
    def test_marked_numbers_are_rewritten_from_the_expectations(self):
        import json
        import tempfile
        with tempfile.TemporaryDirectory() as tmp:
            json.dump({"scenario": "a", "figures": {"axes.el.settling_s": {"value": 13.14, "tolerance": 0.1, "why": "t"},
                                                    "axes.el.overshoot": {"value": 0.0781, "tolerance": 0.005, "why": "o"}}},
                      open(os.path.join(tmp, "a.json"), "w"))
            saved, results.EXPECTED = results.EXPECTED, tmp
            try:
                page = ('el settles in <!--=f("a", "axes.el.settling_s") .1f-->99<!--.--> s, '
                        '<!--=f("a", "axes.el.overshoot") %.1f-->7.8<!--.--> % over, ratio <!--=f("a", "axes.el.settling_s")/2 .2f-->6.57<!--.-->')
                new, changed, errors = results.render_marks(page)
                self.assertEqual(errors, [])
                self.assertEqual([c[:2] for c in changed], [("99", "13.1")])
                self.assertIn("-->13.1<!--.--> s", new)
                _, _, errors = results.render_marks('<!--=f("a", "axes.az.rise_s") .1f-->1<!--.--> <!--=f("b", "x") .1f-->1<!--.-->')
                self.assertEqual(len(errors), 2)
            finally:
                results.EXPECTED = saved


if __name__ == "__main__":
    unittest.main()
