"""`efish run` outputs that survive (docs/simulator.md): SIGINT or SIGTERM mid-run writes the rows
so far and a summary saying "interrupted"; an unwritable --out is refused before the run; a
reused --out loses the stale files of an earlier run; one and two threads give the same run.

Run by ctest (`run_cli`, label integration) with EFISH_BIN and EFISH_SOURCE_DIR set. The signal
is sent once the run reports progress (readiness), not after a fixed time."""
import csv
import json
import os
import signal
import subprocess
import tempfile
import time
import unittest

EFISH = os.environ.get("EFISH_BIN", "efish")
SCALE = int(os.environ.get("EFISH_TIMEOUT_SCALE", "1"))  # > 1 under the sanitizers
SRC = os.environ.get("EFISH_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
DEFAULT = os.path.join(SRC, "scenarios", "default.yaml")


class Run(unittest.TestCase):
    def interrupt(self, sig):
        with tempfile.TemporaryDirectory() as out:
            # Long enough that it is still running when its first progress line comes (10 s):
            # 600 s on the reuse step (~2x real time; the fast step swims it in ~12 s).
            p = subprocess.Popen([EFISH, "run", DEFAULT, "--out", out, "--no-plot",
                                  "--set", "simulation.duration_s=600",
                                  "--set", "electric.step=reuse"],
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            line = p.stderr.readline()  # not a terminal: a progress line every 10 s
            self.assertIn("efish run default:", line)
            p.send_signal(sig)
            stdout, stderr = p.communicate(timeout=300 * SCALE)
            name = "SIGINT" if sig == signal.SIGINT else "SIGTERM"
            self.assertEqual(p.returncode, 128 + sig, stderr)
            self.assertIn(f"efish: interrupted by {name} after", stderr)
            with open(os.path.join(out, "summary.json")) as f:
                summary = json.load(f)
            with open(os.path.join(out, "timeseries.csv")) as f:
                rows = list(csv.DictReader(f))
            self.assertEqual(summary["end_reason"], f"interrupted ({name})")
            # It ran (the first progress line comes after 10 s of wall time: under the sanitizers
            # that can be 0.05 s simulated), and it stopped early.
            self.assertGreater(summary["sim_time_s"], 0.0)
            self.assertLess(summary["sim_time_s"], 600)
            # The rows are every tick up to where it stopped (20 Hz from t = 0).
            self.assertAlmostEqual(float(rows[-1]["t_s"]), summary["sim_time_s"], places=9)
            self.assertEqual(len(rows), round(20 * summary["sim_time_s"]) + 1)
            self.assertTrue(os.path.exists(os.path.join(out, "scenario.resolved.yaml")))

    def test_sigint_writes_the_rows_so_far(self):
        self.interrupt(signal.SIGINT)

    def test_sigterm_writes_the_rows_so_far(self):
        self.interrupt(signal.SIGTERM)

    def test_sigint_while_the_3d_free_space_table_is_built_stops_at_once(self):
        # The 3-D table of the default scenario is minutes of solves: a signal stops it between
        # two solves (it was taken only at the run's first tick, after the whole table).
        with tempfile.TemporaryDirectory() as out:
            p = subprocess.Popen([EFISH, "run", DEFAULT, "--out", out, "--no-plot",
                                  "--set", "electric.model=3d"],
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
            line = p.stderr.readline()  # not a terminal: a progress line every 10 s
            self.assertIn("free-space table (3-D model):", line)
            self.assertNotIn("100.0%", line)
            p.send_signal(signal.SIGINT)
            stdout, stderr = p.communicate(timeout=120 * SCALE)  # one solve is a few seconds
            self.assertEqual(p.returncode, 128 + signal.SIGINT, stderr)
            self.assertIn("efish: interrupted by SIGINT while building the free-space table",
                          stderr)
            self.assertEqual(os.listdir(out), [])  # nothing written, nothing half-written

    def test_an_unwritable_out_is_refused_before_the_run(self):
        start = time.monotonic()
        r = subprocess.run([EFISH, "run", DEFAULT, "--out", "/dev/null/run"],
                           capture_output=True, text=True, timeout=120 * SCALE)
        self.assertEqual(r.returncode, 1)
        self.assertEqual(r.stderr.count("\n"), 1, r.stderr)
        self.assertIn("efish: /dev/null/run: cannot create the output folder", r.stderr)
        self.assertEqual(r.stdout, "")

    def test_one_and_two_threads_give_the_same_run(self):
        # On two threads the fast step shares its blocks, prepares centres ahead and the loop
        # integrates periods ahead beside the solve (docs/simulator.md); on one, none of that.
        # The closed loop carries every bit along: the two series must be the same bytes.
        series = []
        for threads in ("1", "2"):
            with tempfile.TemporaryDirectory() as out:
                env = dict(os.environ, OMP_NUM_THREADS=threads)
                subprocess.run([EFISH, "run", DEFAULT, "--out", out, "--no-plot",
                                "--set", "simulation.duration_s=15"], check=True,
                               capture_output=True, env=env, timeout=600 * SCALE)
                with open(os.path.join(out, "timeseries.csv"), "rb") as f:
                    series.append(f.read())
        self.assertGreater(series[0].count(b"\n"), 300)
        self.assertEqual(series[0], series[1])

    def test_a_reused_out_loses_the_stale_files(self):
        with tempfile.TemporaryDirectory() as out:
            for stale in ("free_space.csv", "currents.png", "trajectory.png"):
                with open(os.path.join(out, stale), "w") as f:
                    f.write("stale")
            with open(os.path.join(out, "notes.txt"), "w") as f:
                f.write("mine")
            subprocess.run([EFISH, "run", DEFAULT, "--out", out, "--no-plot",
                            "--set", "simulation.duration_s=0.2"], check=True, capture_output=True)
            left = sorted(os.listdir(out))
            # The default scenario builds its free-space table anew; the figures are not drawn.
            self.assertEqual(left, ["free_space.csv", "notes.txt", "scenario.resolved.yaml",
                                    "scene.json", "summary.json", "timeseries.csv"])
            with open(os.path.join(out, "free_space.csv")) as f:
                self.assertIn("free-space table built for this run", f.read())


class Calibrate(unittest.TestCase):
    def test_sigint_writes_the_solves_so_far(self):
        with tempfile.TemporaryDirectory() as tmp:
            lab = os.path.join(tmp, "lab.csv")
            subprocess.run([EFISH, "calibrate", "--synthesize", lab], check=True,
                           capture_output=True)
            # Meshes fine enough that the 24 solves take longer than the first progress line.
            config = os.path.join(tmp, "slow.yaml")
            with open(config, "w") as f:
                f.write("scene_element_m: 0.0025\nrobot_element_m: 0.002\n")
            out = os.path.join(tmp, "out")
            os.makedirs(out)
            with open(os.path.join(out, "measured_vs_fitted.png"), "w") as f:
                f.write("stale")
            p = subprocess.Popen([EFISH, "calibrate", lab, "--config", config, "--out", out,
                                  "--no-plot"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                 text=True)
            line = p.stderr.readline()  # not a terminal: a progress line every 10 s
            self.assertIn("efish calibrate: 2-D solves:", line)
            self.assertNotIn("(24/24)", line)
            p.send_signal(signal.SIGINT)
            stdout, stderr = p.communicate(timeout=300 * SCALE)
            self.assertEqual(p.returncode, 128 + signal.SIGINT, stderr)
            self.assertIn("efish: interrupted by SIGINT after", stderr)
            with open(os.path.join(out, "calibration.json")) as f:
                c = json.load(f)
            self.assertEqual(c["end_reason"], "interrupted (SIGINT)")
            self.assertFalse(c["fitted"])
            self.assertEqual(c["configurations_total"], 24)
            self.assertGreater(c["configurations_solved"], 0)
            self.assertLess(c["configurations_solved"], 24)
            solved = [s for s in c["solves_2d"] if s["currents_2d_A_per_m"] is not None]
            self.assertEqual(len(solved), c["configurations_solved"])
            self.assertTrue(all(len(s["currents_2d_A_per_m"]) == 5 for s in solved))
            with open(os.path.join(out, "calibration.md")) as f:
                self.assertIn("interrupted (SIGINT)", f.read())
            self.assertFalse(os.path.exists(os.path.join(out, "measured_vs_fitted.png")))


if __name__ == "__main__":
    unittest.main()
