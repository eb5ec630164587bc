"""`efish sweep` as a user runs it (docs/sweep.md): the same sweep serially, on two threads and
under `mpirun -n 2` writes the same sweep.csv; a sweep killed midway resumes to the same file.

Run by ctest (`sweep_cli`, label integration) with EFISH_BIN set. The kill waits for finished
runs on disk (readiness), not for a time."""
import os
import signal
import subprocess
import tempfile
import time
import unittest

EFISH = os.environ.get("EFISH_BIN", "efish")
SCALE = int(os.environ.get("EFISH_TIMEOUT_SCALE", "1"))  # > 1 under the sanitizers
# Root in a container, and more ranks than cores on a laptop: the flags docs/sweep.md gives.
MPIRUN = ["mpirun", "--allow-run-as-root", "--oversubscribe"]

BASE = """schema_version: 1
tank: {size_m: [1.4, 0.8]}
objects: [{name: A, center_m: [0.5, -0.25], radius_m: 0.03}]
robot: {start: {position_m: [0.0, 0.0]}}
electric: {element_size_m: 0.03, robot_element_size_m: 0.012}
simulation: {duration_s: 0.6}
"""

SWEEP = """sweep_version: 1
base: base.yaml
grid:
  robot.gait.frequency_hz: [0.8, 1.2]
  robot.start.heading_deg: [0, 15]
  objects[0].center_m: [[0.5, -0.25], [0.4, -0.2]]
  robot.start.position_m: [[0.0, 0.0], [3.0, 0.0]]
"""


def read(path):
    with open(path) as f:
        return f.read()


class Sweep(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = tempfile.mkdtemp(prefix="efish_sweep_cli_")
        with open(os.path.join(cls.dir, "base.yaml"), "w") as f:
            f.write(BASE)
        cls.sweep = os.path.join(cls.dir, "sweep.yaml")
        with open(cls.sweep, "w") as f:
            f.write(SWEEP)
        cls.serial = os.path.join(cls.dir, "serial")
        cls.run_sweep(["--out", cls.serial, "--jobs", "1"], expect=4)
        cls.csv = read(os.path.join(cls.serial, "sweep.csv"))

    @classmethod
    def run_sweep(cls, args, expect=4, prefix=()):
        env = dict(os.environ)
        if prefix and SCALE > 1:
            # Sanitized build under mpirun: OpenMPI keeps allocations of its own (and of the
            # components it loads, whose frames LeakSanitizer cannot name) until exit, and the
            # leak report would fail the ranks. Leak checking is off for them only; the address
            # and UB checks stay, and the serial and threaded sweeps keep leak checking.
            env["ASAN_OPTIONS"] = ":".join(filter(None, [env.get("ASAN_OPTIONS"), "detect_leaks=0"]))
        r = subprocess.run([*prefix, EFISH, "sweep", cls.sweep, "--no-plot", *args],
                           capture_output=True, text=True, timeout=900 * SCALE, env=env)
        # 4: some runs failed (the robot outside the tank, on purpose), each a row with its error.
        assert r.returncode == expect, (r.returncode, r.stdout, r.stderr)
        return r

    def test_serial_sweep_has_every_run_and_the_failures_as_rows(self):
        lines = self.csv.strip().split("\n")
        self.assertEqual(len(lines), 1 + 16)
        self.assertEqual(sum(",ok,time limit," in l for l in lines), 8)
        self.assertEqual(sum("robot lies outside the tank" in l for l in lines), 8)

    def test_threads_and_mpi_ranks_write_the_same_csv(self):
        threads = os.path.join(self.dir, "threads")
        self.run_sweep(["--out", threads, "--jobs", "2"])
        self.assertEqual(read(os.path.join(threads, "sweep.csv")), self.csv)
        mpi = os.path.join(self.dir, "mpi")
        r = self.run_sweep(["--out", mpi], prefix=[*MPIRUN, "-n", "2"])
        self.assertIn("MPI: 2 ranks", r.stdout)
        self.assertEqual(read(os.path.join(mpi, "sweep.csv")), self.csv)

    def test_a_killed_sweep_resumes_to_the_same_csv(self):
        out = os.path.join(self.dir, "killed")
        runs = os.path.join(out, "runs")
        p = subprocess.Popen([EFISH, "sweep", self.sweep, "--out", out, "--jobs", "1", "--no-plot"],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        # Finished runs only: a run being written is a .tmp file beside them (WriteFileAtomic).
        def finished():
            return len([f for f in os.listdir(runs) if f.endswith(".json")]) if os.path.isdir(runs) else 0
        deadline = time.monotonic() + 600
        while time.monotonic() < deadline and p.poll() is None:
            if finished() >= 3:
                break
            time.sleep(0.02)
        self.assertIsNone(p.poll(), "the sweep ended before it could be killed")
        p.send_signal(signal.SIGKILL)
        p.wait()
        done = finished()
        self.assertGreaterEqual(done, 3)
        self.assertLess(done, 16)
        self.assertFalse(os.path.exists(os.path.join(out, "sweep.csv")))
        r = self.run_sweep(["--out", out, "--jobs", "2"])
        self.assertIn(f"{done} already done", r.stdout)
        self.assertEqual(read(os.path.join(out, "sweep.csv")), self.csv)

    def test_a_bad_sweep_file_is_one_line_and_exit_1(self):
        bad = os.path.join(self.dir, "bad.yaml")
        with open(bad, "w") as f:
            f.write("sweep_version: 1\nbase: base.yaml\ngrid:\n  robot.gait.freqency_hz: [1]\n")
        for prefix in ([], [*MPIRUN, "-n", "2"]):
            r = subprocess.run([*prefix, EFISH, "sweep", bad, "--out", os.path.join(self.dir, "bad")],
                               capture_output=True, text=True, timeout=300 * SCALE)
            self.assertNotEqual(r.returncode, 0)
            lines = [l for l in r.stderr.splitlines() if l.startswith("efish:")]
            self.assertEqual(len(lines), 1, r.stderr)
            self.assertIn("bad.yaml:4: robot.gait.freqency_hz: not a key of the base scenario", lines[0])


if __name__ == "__main__":
    unittest.main()
