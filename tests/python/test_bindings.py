"""The Python module against the efish tool (docs/python.md): each binding gives what the CLI
gives for the same input, and bad input raises efish.InputError with efish's message.

Run by ctest (`python_bindings`, label python) with PYTHONPATH=<build>/python, EFISH_BIN and
EFISH_SOURCE_DIR set."""
import csv
import json
import math
import os
import subprocess
import tempfile
import unittest

import numpy as np

import efish

EFISH = os.environ.get("EFISH_BIN", "efish")
SCALE = int(os.environ.get("EFISH_TIMEOUT_SCALE", "1"))  # > 1 under the sanitizers
SRC = os.environ.get("EFISH_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
DEFAULT = os.path.join(SRC, "scenarios", "default.yaml")
CURRENTS_3D = os.path.join(SRC, "scenarios", "currents_3d.yaml")
# A coarse 3-D robot (seconds, not a minute).
COARSE_3D = ["electric.mesh_3d.robot_element_size_m=0.014", "electric.mesh_3d.electrode_shape=patch"]
# Wall-clock fields differ from run to run.
WALL = {"wall_time_s", "realtime_factor", "electric_time_s", "electric_wait_s"}


def cli(*args, check=True):
    r = subprocess.run([EFISH, *args], capture_output=True, text=True, timeout=900 * SCALE)
    if check:
        assert r.returncode == 0, (args, r.returncode, r.stderr)
    return r


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(row for row in f if not row.startswith("#")))
    return rows[0], np.array([[float(x) for x in r] for r in rows[1:]])


class Scenarios(unittest.TestCase):
    def test_resolved_yaml_is_what_run_check_prints(self):
        s = efish.load_scenario(DEFAULT, set=["robot.gait.frequency_hz=1.1", "objects[0].radius_m=0.04"])
        out = cli("run", "--check", DEFAULT, "--set", "robot.gait.frequency_hz=1.1",
                  "--set", "objects[0].radius_m=0.04").stdout
        self.assertEqual(s.yaml(), out)
        self.assertEqual(s.name, "default")
        d = efish.scenario_dict(s)
        self.assertEqual(d["robot"]["gait"]["frequency_hz"], 1.1)
        self.assertEqual(d["objects"][0]["radius_m"], 0.04)
        with open(DEFAULT) as f:
            text = f.read()
        self.assertEqual(efish.parse_scenario(text, "d.yaml").yaml(), efish.load_scenario(DEFAULT).yaml())

    def test_bad_input_raises_with_the_message(self):
        with self.assertRaises(efish.InputError) as e:
            efish.load_scenario(DEFAULT, set=["robot.gait.frequency_hz=-1"])
        self.assertIn("robot.gait.frequency_hz: expected a positive number, got -1", str(e.exception))
        self.assertIsInstance(e.exception, ValueError)
        with self.assertRaises(efish.InputError) as e:
            efish.parse_scenario("schema_version: 1\nwater: {conductivity_S_m: abc}\n", "w.yaml")
        cli_err = cli("run", "--check", "/nonexistent.yaml", check=False).stderr
        with self.assertRaises(efish.InputError) as e2:
            efish.load_scenario("/nonexistent.yaml")
        self.assertIn(str(e2.exception), cli_err)
        with self.assertRaises(efish.InputError) as e:
            efish.load_scenario(DEFAULT, set=["objects[5].radius_m=1"])
        self.assertIn("there is no [5]", str(e.exception))


class Types(unittest.TestCase):
    """Arguments of the wrong type are a TypeError naming the argument (None was the path
    "None"; a str `set` was split into one override per character)."""

    def test_paths_and_overrides_of_the_wrong_type(self):
        for bad in (None, 3, 2.5):
            with self.assertRaises(TypeError) as e:
                efish.load_scenario(bad)
            self.assertIn("path: expected a path (str or os.PathLike)", str(e.exception))
            with self.assertRaises(TypeError):
                efish.run(bad)
        with self.assertRaises(TypeError) as e:
            efish.load_scenario(DEFAULT, set=[1])
        self.assertIn("set: expected", str(e.exception))
        with self.assertRaises(TypeError):
            efish.parse_scenario(None)
        with self.assertRaises(TypeError):
            efish.calibrate(None)

    def test_one_string_is_one_override_and_paths_may_be_pathlike(self):
        import pathlib
        s = efish.load_scenario(pathlib.Path(DEFAULT), set="simulation.duration_s=2.5")
        self.assertEqual(efish.scenario_dict(s)["simulation"]["duration_s"], 2.5)
        self.assertEqual(efish.scenario_dict(efish.load_scenario(DEFAULT, set=None))["name"], "default")

    def test_a_pose_or_joints_of_the_wrong_length_name_themselves(self):
        with self.assertRaises(efish.InputError) as e:
            efish.currents(DEFAULT, pose=(0.0, 0.0))
        self.assertIn("pose: expected (x_m, y_m, heading_deg) of the nose (3 numbers), got 2",
                      str(e.exception))
        with self.assertRaises(efish.InputError) as e:
            efish.currents(DEFAULT, joints_deg=(1, 2, 3))
        self.assertIn("joints_deg: expected (q1, q2) [deg] (2 numbers), got 3", str(e.exception))
        with self.assertRaises(efish.InputError) as e:
            efish.currents(DEFAULT, pose=("a", 0, 0))
        self.assertIn("pose: expected", str(e.exception))
        with self.assertRaises(efish.InputError) as e:  # it said "robot lies outside the tank"
            efish.currents(DEFAULT, pose=(5, 0, 0))
        self.assertIn("pose=(5, 0, 0): default: robot.start.position_m: the robot's body at its "
                      "start pose is not inside the tank", str(e.exception))


class Run(unittest.TestCase):
    def test_ctrl_c_stops_a_run_and_raises_keyboard_interrupt(self):
        """SIGINT during efish.run: a KeyboardInterrupt (the run went on to its end, deaf to
        it, with the GIL released). The child says when the run starts (readiness)."""
        import signal
        import time
        code = ("import sys, efish\n"
                "s = efish.load_scenario(sys.argv[1], set=['simulation.duration_s=100000'])\n"
                "try:\n"
                "    print('ready', flush=True)\n"
                "    efish.run(s)\n"
                "except KeyboardInterrupt:\n"
                "    print('interrupted', flush=True)\n"
                "    sys.exit(7)\n")
        p = subprocess.Popen(["/usr/bin/python3", "-c", code, DEFAULT], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=os.environ)
        self.assertEqual(p.stdout.readline().strip(), "ready")
        time.sleep(0.3)  # into the run's C++ (a run of 1e5 s, half an hour: it cannot end first)
        p.send_signal(signal.SIGINT)
        # The timeout turns deafness (the run going on to its end) into a failure.
        out, err = p.communicate(timeout=120 * SCALE)
        self.assertEqual(p.returncode, 7, err)
        self.assertIn("interrupted", out)


    def check_run_against_cli(self, path, set_, rows):
        r = efish.run(path, set=set_)
        with tempfile.TemporaryDirectory() as out:
            cli("run", path, *[a for kv in set_ for a in ("--set", kv)], "--out", out, "--no-plot")
            with open(os.path.join(out, "summary.json")) as f:
                summary = json.load(f)
            columns, data = read_csv(os.path.join(out, "timeseries.csv"))
        self.assertEqual({k: v for k, v in r["summary"].items() if k not in WALL},
                         {k: v for k, v in summary.items() if k not in WALL})
        self.assertEqual(list(r["timeseries"].keys()), columns)
        for c, name in enumerate(columns):
            np.testing.assert_array_equal(r["timeseries"][name], data[:, c], err_msg=name)
        self.assertEqual(len(r["timeseries"]["t_s"]), rows)
        return r["summary"]

    def test_run_gives_the_cli_summary_and_time_series(self):
        summary = self.check_run_against_cli(DEFAULT, ["simulation.duration_s=1.0"], 21)
        self.assertEqual(summary["model"], "2d")

    def test_a_3d_run_gives_the_cli_summary_and_time_series(self):
        summary = self.check_run_against_cli(CURRENTS_3D, COARSE_3D + ["simulation.duration_s=0.2"],
                                             5)
        self.assertEqual(summary["model"], "3d")
        self.assertGreater(summary["current_error_estimate_relative"], 0.0)

    def test_a_scenario_object_and_overrides(self):
        s = efish.load_scenario(DEFAULT)
        r = efish.run(s, set=["simulation.duration_s=0.2", "robot.present=true"])
        self.assertEqual(r["summary"]["sim_time_s"], 0.2)
        with self.assertRaises(efish.InputError) as e:
            efish.run(s, set=["robot.start.position_m=[5, 0]"])
        self.assertIn("outside the tank", str(e.exception))


class Currents(unittest.TestCase):
    def check_against_cli(self, path, set_):
        py = efish.currents(path, set=set_, field=(-0.3, 0.3, 4, -0.2, 0.2, 3))
        args = ["currents", path, "--field", "-0.3:0.3:4,-0.2:0.2:3"]
        for s in set_:
            args += ["--set", s]
        with tempfile.TemporaryDirectory() as out:
            report = json.loads(cli(*args, "--out", out).stdout)
            columns, field = read_csv(os.path.join(out, "field.csv"))
        mesh = py.pop("mesh")
        grid = py.pop("field")
        report.pop("field_csv")
        self.assertEqual(py, report)
        self.assertEqual(list(grid.keys()), columns)
        for c, name in enumerate(columns):
            np.testing.assert_array_equal(grid[name], field[:, c], err_msg=name)
        self.assertEqual(len(mesh["electrode"]), report["elements"])
        return py, mesh

    def test_2d_currents_field_and_mesh_match_the_cli(self):
        py, mesh = self.check_against_cli(DEFAULT, [])
        self.assertEqual(mesh["segments_m"].shape, (py["elements"], 2, 2))
        self.assertEqual(set(np.unique(mesh["electrode"])), {-1, 0, 1, 2, 3, 4})
        self.assertIn("tank", mesh["boundary_names"])

    def test_3d_currents_field_and_mesh_match_the_cli(self):
        py, mesh = self.check_against_cli(CURRENTS_3D, COARSE_3D)
        self.assertEqual(py["model"], "3d")
        self.assertEqual(mesh["triangles"].shape, (py["elements"], 3))
        self.assertLess(mesh["triangles"].max(), len(mesh["vertices_m"]))

    def test_a_pose_is_the_start_pose_the_cli_sets(self):
        py = efish.currents(DEFAULT, pose=(-0.2, 0.1, 30.0), joints_deg=(10.0, -5.0))
        report = json.loads(cli("currents", DEFAULT, "--set", "robot.start.position_m=[-0.2, 0.1]",
                                "--set", "robot.start.heading_deg=30", "--set",
                                "robot.joints_deg=[10, -5]").stdout)
        py.pop("mesh")
        self.assertEqual(py, report)
        self.assertNotEqual(py["currents_A"], efish.currents(DEFAULT)["currents_A"])

    def test_bad_field_raises(self):
        with self.assertRaises(efish.InputError) as e:
            efish.currents(DEFAULT, field=(0.3, -0.3, 4, -0.2, 0.2, 3))
        self.assertIn("x1 > x0", str(e.exception))
        with self.assertRaises(efish.InputError) as e:
            efish.currents(DEFAULT, set=["robot.present=false"])
        self.assertIn("no electrode", str(e.exception))


class DynamicsBinding(unittest.TestCase):
    def setUp(self):
        self.dyn = efish.Dynamics(efish.load_scenario(DEFAULT))
        rng = np.random.default_rng(4)
        self.q, self.qd = rng.normal(0, 0.4, 2), rng.normal(0, 1.0, 2)
        self.v0 = rng.normal(0, 0.1, 6)

    def test_inverse_undoes_forward(self):
        tau = np.array([0.02, -0.01])
        f = self.dyn.forward(self.q, self.qd, tau, v0=self.v0)
        inv = self.dyn.inverse(self.q, self.qd, f["qdd"], v0=self.v0)
        np.testing.assert_allclose(inv["tau"], tau, rtol=0, atol=1e-12)
        np.testing.assert_allclose(inv["a0"], f["a0"], rtol=0, atol=1e-10)

    def test_mass_matrix_gives_the_kinetic_energy(self):
        h = self.dyn.mass_matrix(self.q)
        self.assertEqual(h.shape, (8, 8))
        np.testing.assert_allclose(h, h.T, atol=1e-14)
        self.assertGreater(np.linalg.eigvalsh(h).min(), 0)
        nu = np.concatenate([self.v0, self.qd])
        self.assertAlmostEqual(self.dyn.kinetic_energy(self.q, self.qd, v0=self.v0),
                               0.5 * nu @ h @ nu, delta=1e-12)

    def test_bad_state_raises(self):
        with self.assertRaises(efish.InputError) as e:
            self.dyn.forward([0.1], self.qd, [0, 0])
        self.assertIn("q: expected a 1-D array of 2 numbers", str(e.exception))
        with self.assertRaises(efish.InputError) as e:
            self.dyn.forward(self.q, self.qd, [0, math.nan])
        self.assertIn("tau: expected finite numbers", str(e.exception))
        with self.assertRaises(efish.InputError) as e:
            self.dyn.forward(self.q, self.qd, [0, 0], orientation=[1, 1, 0, 0])
        self.assertIn("unit quaternion", str(e.exception))


class Reports(unittest.TestCase):
    def test_convergence_report_is_the_cli_json(self):
        py = efish.convergence("bem", quick=True)
        with tempfile.TemporaryDirectory() as out:
            cli("convergence", "bem", "--quick", "--no-plot", "--out", out, check=False)
            with open(os.path.join(out, "bem_convergence.json")) as f:
                self.assertEqual(py, json.load(f))
        with self.assertRaises(efish.InputError) as e:
            efish.convergence("fem")
        self.assertIn("expected bem or bem3d", str(e.exception))

    def test_calibration_fit_is_the_cli_json(self):
        with tempfile.TemporaryDirectory() as out:
            data = os.path.join(out, "lab.csv")
            cli("calibrate", "--synthesize", data, "--configs", "3", "--noise", "0.01", "--seed", "5")
            cli("calibrate", data, "--out", out, "--no-plot")
            with open(os.path.join(out, "calibration.json")) as f:
                expected = json.load(f)
            py = efish.calibrate(data)
            self.assertEqual(py, expected)
            self.assertGreater(py["eta_m"], 0)
            with self.assertRaises(efish.InputError) as e:
                efish.calibrate(os.path.join(out, "missing.csv"))
            self.assertIn("missing.csv", str(e.exception))


if __name__ == "__main__":
    unittest.main()
