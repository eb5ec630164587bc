"""The paper's reproduction: `efish paper --quick`, then its report against the targets.

Run by ctest (`paper_report`, label validation: about 1.5 min on two idle cores) with EFISH_BIN
and EFISH_SOURCE_DIR set; `ctest --preset validation` or scripts/report.sh runs it. It asserts the
targets (docs/simulator.md) that the report claims to meet; the figures that miss the paper (the drops are
about half the paper's) are printed, not asserted.
"""
import json
import os
import subprocess
import sys
import tempfile
import unittest

EFISH = os.environ.get("EFISH_BIN", "efish")
SRC = os.environ.get("EFISH_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
FIGURES = os.path.join(SRC, "apps", "efish", "plots", "paper_figures.py")


class PaperReport(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="efish_paper_")
        cls.out = cls.tmp.name
        subprocess.run([EFISH, "paper", "--quick", "--out", cls.out,
                        "--scenarios", os.path.join(SRC, "paper")], check=True)
        with open(os.path.join(cls.out, "report.json")) as fh:
            cls.rows = {r["quantity"]: r["ours"] for r in json.load(fh)}
        for name, value in cls.rows.items():
            print(f"  {name}: {value}", file=sys.stderr)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def ours(self, quantity):
        self.assertIn(quantity, self.rows)
        value = self.rows[quantity]
        self.assertIsNotNone(value, quantity)
        return value

    def test_each_side_electrode_sees_its_own_sides_object(self):
        self.assertGreater(self.ours("I1 drop near B (left), mean currents"),
                           3 * abs(self.ours("I1 change near A (right)")))
        self.assertGreater(self.ours("I3 drop near A (right)"),
                           3 * abs(self.ours("I3 change near B (left)")))

    def test_the_front_electrode_sees_both_objects_and_the_wall(self):
        for q in ("I2 drop near A", "I2 drop near B", "mean I2 drop at the wall (last sample, no objects)"):
            self.assertGreater(self.ours(q), 1.0, q)  # percent
        # The wall is noticeable (1 % on the mean front current) only within about 0.2-0.3 m.
        onset = self.ours("wall effect on mean I2 (1 % below its value at d = 0.5 m) from d =")
        self.assertGreaterEqual(onset, 0.2)
        self.assertLessEqual(onset, 0.3)

    def test_the_period_mean_cuts_the_ripple_five_times(self):
        for i in (1, 3):
            self.assertGreaterEqual(self.ours(f"ripple reduction by the period mean (I{i})"), 5.0)

    def test_the_correction_flattens_the_corner_turn(self):
        self.assertGreaterEqual(
            self.ours("reduction of the I3 variation by the correction (between C and E)"), 3.0)
        self.assertGreaterEqual(self.ours("same turn in unbounded water: reduction by the correction"), 3.0)
        # What the correction leaves in the tank is the tank's own influence along the path: the
        # residual is no larger than that influence plus the unbounded run's residual.
        left = self.ours("variation of corrected I3 between C and E")
        tank = self.ours("variation between C and E of the tank's influence on corrected I3 "
                         "(tank - unbounded, same path)")
        free = self.ours("same turn in unbounded water: variation of corrected I3 between C and E")
        self.assertLessEqual(left, tank + free)

    def test_the_closed_loop_stays_in_the_corner_60_s(self):
        self.assertGreaterEqual(self.ours("closed-loop corner scenario: time with the head in the tank"), 60.0)

    def test_the_figures_are_drawn_and_can_be_redrawn(self):
        for png in ("fig07_straight_trajectory.png", "fig09_currents_vs_wall_distance.png",
                    "fig13_correction.png", "fig14_corner_avoidance.png"):
            self.assertGreater(os.path.getsize(os.path.join(self.out, png)), 1000, png)
        # Measuring and drawing again over the same folder (its own figures now in it) gives the
        # same report, and leaves no temporary file.
        before = open(os.path.join(self.out, "report.json")).read()
        subprocess.run([EFISH, "paper", "--report-only", "--out", self.out], check=True)
        self.assertEqual(open(os.path.join(self.out, "report.json")).read(), before)
        subprocess.run(["/usr/bin/python3", FIGURES, self.out], check=True)
        self.assertEqual(open(os.path.join(self.out, "report.json")).read(), before)
        self.assertFalse(any(n.endswith(".tmp") for n in os.listdir(self.out)))


# The same studies on the 3-D model (`--set electric.model=3d`), coarse and short (0.3 s a run:
# about 2.5 min on two cores, the fig. 12 table most of it): every run, the field map around A
# in the plane of the robot's axis, the 3-D free-space table and the figures are written; what
# 0.3 s cannot measure is n/a in the report, never NaN.
COARSE_3D = ["electric.model=3d", "electric.mesh_3d.robot_element_size_m=0.02",
             "electric.mesh_3d.electrode_element_size_m=0.008", "electric.mesh_3d.accuracy=0.04",
             "electric.mesh_3d.tank_element_size_m=0.1", "simulation.duration_s=0.3"]


class PaperIn3d(unittest.TestCase):
    def test_every_study_runs_on_the_3d_model(self):
        with tempfile.TemporaryDirectory(prefix="efish_paper3d_") as out:
            sets = [a for kv in COARSE_3D for a in ("--set", kv)]
            subprocess.run([EFISH, "paper", "--quick", "--out", out,
                            "--scenarios", os.path.join(SRC, "paper")] + sets, check=True)
            for run in ("straight", "straight_free", "corner_turn", "corner_turn_free",
                        "corner_avoidance"):
                with open(os.path.join(out, run, "summary.json")) as fh:
                    summary = json.load(fh)
                self.assertEqual(summary.get("model"), "3d", run)
                self.assertAlmostEqual(summary["sim_time_s"], 0.3, places=6)
            with open(os.path.join(out, "free_space.csv")) as fh:
                self.assertIn("3-D model, compressed", fh.read())
            with open(os.path.join(out, "field", "scene.json")) as fh:
                names = [b["name"] for b in json.load(fh)["boundaries"]]
            self.assertIn("robot", names)
            self.assertIn("object 'A'", names)
            with open(os.path.join(out, "field", "field.csv")) as fh:
                rows = [line.split(",") for line in fh if line[0] not in "#x"]
            self.assertEqual(len(rows), 101 * 101)
            phi = [float(r[2]) for r in rows]
            self.assertTrue(all(abs(v) < 10.0 for v in phi))  # within the electrodes' +-5 V
            self.assertGreater(max(phi) - min(phi), 1e-3)
            with open(os.path.join(out, "report.md")) as fh:
                report = fh.read()
            self.assertNotIn("nan", report)
            self.assertNotIn("inf |", report)
            self.assertGreater(os.path.getsize(os.path.join(out, "fig08_field_around_A.png")), 1000)


if __name__ == "__main__":
    unittest.main()
