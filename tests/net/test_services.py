"""The networked framework as separate processes on loopback (docs/protocol.md).

Run by ctest (`net_services`, label integration) with EFISH_BIN and EFISH_SOURCE_DIR set.
Each test uses its own ports, so the file can run beside other tests. The ports (270xx) are below
Linux's ephemeral range (32768-60999): a port inside it can be taken as the source port of an
outgoing connection (one test's client sockets) and then fail to bind ("Address already in use").
"""
import csv
import json
import math
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import unittest

import zmq

EFISH = os.environ.get("EFISH_BIN", "efish")
SRC = os.environ.get("EFISH_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
DEFAULT = os.path.join(SRC, "scenarios", "default.yaml")
CONTROLLER = os.path.join(SRC, "examples", "avoid_controller.py")
COMPARED = ["x_m", "y_m", "heading_deg", "q1_deg", "q2_deg", "tau1_Nm", "tau2_Nm",
            "alpha_deg"] + [f"{p}{i}_A" for p in ("I", "Ibar", "Ic") for i in range(1, 6)]


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows


def read_json(path):
    with open(path) as f:
        return json.load(f)


def envelope(type_, **fields):
    return json.dumps({"protocol": "efish", "version": 1, "type": type_, **fields}).encode()


class Services:
    """Starts efish services (or other programs) with one set of ports and cleans them up."""

    def __init__(self, test, base_port, duration_s=10.0, extra=()):
        self.test = test
        self.ports = {"swim": base_port, "electric": base_port + 1, "control": base_port + 2}
        self.sets = [f"simulation.duration_s={duration_s}"] + list(extra)
        for name, port in self.ports.items():
            self.sets.append(f"network.{name}_endpoint=tcp://127.0.0.1:{port}")
        self.tmp = tempfile.mkdtemp(prefix="efish_net_")
        self.procs = []

    def endpoint(self, name):
        return f"tcp://127.0.0.1:{self.ports[name]}"

    def set_args(self):
        out = []
        for s in self.sets:
            out += ["--set", s]
        return out

    def start(self, args, name):
        log = open(os.path.join(self.tmp, name + ".log"), "w")
        p = subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT)
        p.log_path, p.log_file = log.name, log
        self.procs.append(p)
        return p

    def serve(self, service, *more):
        return self.start([EFISH, "serve", service, DEFAULT, *self.set_args(), *more], service)

    def run_inprocess(self, out):
        r = subprocess.run([EFISH, "run", DEFAULT, "--out", out, "--no-plot", *self.set_args()],
                           capture_output=True, text=True)
        self.test.assertEqual(r.returncode, 0, r.stderr)

    def log(self, p):
        with open(p.log_path) as f:
            return f.read()

    def wait(self, p, timeout=120):
        try:
            return p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.test.fail(f"process {p.args[:3]} did not end within {timeout} s")

    def close(self):
        for p in self.procs:
            if p.poll() is None:
                p.kill()
                p.wait()
            p.log_file.close()


def request(endpoint, payload, timeout_ms=5000):
    """One request on a fresh REQ socket; returns the parsed reply (None on timeout)."""
    ctx = zmq.Context.instance()
    s = ctx.socket(zmq.REQ)
    s.setsockopt(zmq.LINGER, 0)
    s.setsockopt(zmq.RCVTIMEO, timeout_ms)
    s.connect(endpoint)
    try:
        s.send(payload)
        return json.loads(s.recv())
    except zmq.Again:
        return None
    finally:
        s.close()


def wait_for(endpoint, timeout_s=60):
    t0 = time.time()
    while time.time() - t0 < timeout_s:
        r = request(endpoint, envelope("ping"), timeout_ms=500)
        if r is not None:
            return r
    raise AssertionError(f"no service answered at {endpoint} within {timeout_s} s")


class NetworkedRun(unittest.TestCase):
    def setUp(self):
        self.services = None

    def tearDown(self):
        if self.services:
            self.services.close()

    def assertSameRun(self, ref_dir, net_dir, tol=1e-9):
        a, b = read_csv(os.path.join(ref_dir, "timeseries.csv")), read_csv(
            os.path.join(net_dir, "timeseries.csv"))
        self.assertEqual(len(a), len(b))
        self.assertGreater(len(a), 150)
        worst = 0.0
        for ra, rb in zip(a, b):
            for k in COMPARED:
                worst = max(worst, abs(float(ra[k]) - float(rb[k])))
        self.assertLessEqual(worst, tol)
        sa = read_json(os.path.join(ref_dir, "summary.json"))
        sb = read_json(os.path.join(net_dir, "summary.json"))
        self.assertEqual(sa["end_reason"], sb["end_reason"])
        return a

    def test_lockstep_three_processes_reproduce_efish_run(self):
        sv = self.services = Services(self, 27010)
        ref = os.path.join(sv.tmp, "ref")
        sv.run_inprocess(ref)
        el, co = sv.serve("electric"), sv.serve("control")
        out = os.path.join(sv.tmp, "net")
        sw = sv.serve("swim", "--out", out, "--no-plot")
        self.assertEqual(sv.wait(sw), 0, sv.log(sw))
        self.assertEqual(sv.wait(el), 0, sv.log(el))  # shut down by the swimming service
        self.assertEqual(sv.wait(co), 0, sv.log(co))
        rows = self.assertSameRun(ref, out)
        # The closed loop did steer (the comparison is not of two straight lines).
        self.assertGreater(max(abs(float(r["alpha_cmd_deg"])) for r in rows), 1.0)
        summary = read_json(os.path.join(out, "summary.json"))
        self.assertEqual(summary["network"]["ticks"], len(rows))
        self.assertEqual(summary["network"]["clock"], "lockstep")

    def python_controller_run(self, base_port, law, scenario_sets=()):
        sv = self.services = Services(self, base_port, extra=scenario_sets)
        table_dir = os.path.join(sv.tmp, "table")
        # One table file for both runs: the C++ controller loads it, the Python one reads it.
        r = subprocess.run([EFISH, "table", "free-space", "--scenario", DEFAULT, "--samples", "20",
                            "--out", os.path.join(table_dir, "fs.csv")], capture_output=True,
                           text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        table = os.path.join(table_dir, "fs.csv")
        sv.sets.append(f"control.free_space_table={table}")
        ref = os.path.join(sv.tmp, "ref")
        sv.run_inprocess(ref)
        el = sv.serve("electric")
        py = sv.start(["/usr/bin/python3", CONTROLLER, "--endpoint", sv.endpoint("control"),
                       "--table", table, "--law", law], "python")
        out = os.path.join(sv.tmp, "net")
        sw = sv.serve("swim", "--out", out, "--no-plot")
        self.assertEqual(sv.wait(sw), 0, sv.log(sw))
        self.assertEqual(sv.wait(py), 0, sv.log(py))
        self.assertEqual(sv.wait(el), 0)
        rows = self.assertSameRun(ref, out, tol=1e-9)
        self.assertGreater(max(abs(float(r["alpha_cmd_deg"])) for r in rows), 1.0)

    def test_python_controller_drives_the_simulation(self):
        # The looming law of scenarios/default.yaml.
        self.python_controller_run(27020, "looming")

    def test_python_controller_with_the_library_default_law(self):
        self.python_controller_run(27090, "start", [
            "control.baseline=start", "control.front_term=deviation", "control.beta_h=-1000",
            "control.dead_zone=0.1", "control.max_curvature_deg=30", "control.hold_turn_periods=0"])

    def test_killing_the_controller_mid_run_stops_cleanly_with_outputs(self):
        sv = self.services = Services(self, 27030, duration_s=60,
                                      extra=["network.timeout_s=1.5"])
        el, co = sv.serve("electric"), sv.serve("control")
        out = os.path.join(sv.tmp, "net")
        sw = sv.serve("swim", "--out", out, "--no-plot")
        wait_for(sv.endpoint("swim"))
        t0 = time.time()
        while time.time() - t0 < 60:
            st = request(sv.endpoint("swim"), envelope("status"))
            if st and st["t_s"] > 2.0:
                break
            time.sleep(0.1)
        co.kill()
        self.assertEqual(sv.wait(sw), 4, sv.log(sw))  # peer lost
        self.assertIn("control service", sv.log(sw))
        self.assertIn("did not reply within 1.5 s", sv.log(sw))
        summary = read_json(os.path.join(out, "summary.json"))
        self.assertTrue(summary["end_reason"].startswith("peer lost"), summary["end_reason"])
        rows = read_csv(os.path.join(out, "timeseries.csv"))
        self.assertGreaterEqual(float(rows[-1]["t_s"]), 1.9)
        self.assertTrue(all(len(r) == len(rows[0]) for r in rows))
        self.assertEqual(sv.wait(el), 0)  # told to shut down

    def test_garbage_oversized_and_wrong_version_get_error_replies(self):
        sv = self.services = Services(self, 27040, extra=["network.autostart=false"])
        el, co = sv.serve("electric"), sv.serve("control")
        out = os.path.join(sv.tmp, "net")
        sw = sv.serve("swim", "--out", out, "--no-plot")
        for name in ("electric", "control", "swim"):
            ep = wait_for(sv.endpoint(name)) and sv.endpoint(name)
            cases = {
                b"\x00\xffnot json at all": "malformed",
                b"x" * (2 * 1048576): "too_large",
                json.dumps({"protocol": "efish", "version": 99, "type": "hello"}).encode():
                    "version",
                envelope("teleport"): "unknown_type",
            }
            for payload, code in cases.items():
                r = request(ep, payload)
                self.assertIsNotNone(r, f"{name}: no reply to a {code} message")
                self.assertEqual(r["type"], "error", f"{name}: {r}")
                self.assertEqual(r["code"], code, f"{name}: {r}")
                self.assertTrue(r["message"])
            # Raw bytes that are not even ZeroMQ: the connection is dropped, the service lives
            # and answers the very next request. (Before the services refused unversioned ZMTP,
            # about 1 such connection in 40 made the next request vanish: 40 per service.)
            for k in range(40):
                with socket.create_connection(("127.0.0.1", sv.ports[name])) as raw:
                    raw.sendall(os.urandom(4096))
                alive = request(ep, envelope("ping"), 3000)
                self.assertIsNotNone(alive, f"{name}: no reply to the ping after raw bytes {k}")
                self.assertEqual(alive["type"], "pong", f"{name}: {alive}")
        bad_body = request(sv.endpoint("electric"), envelope("solve", body={"t_s": 0}))
        self.assertEqual(bad_body["code"], "bad_field")
        self.assertIn("solve.body.nose", bad_body["message"])
        self.assertIn("rejected a message (too_large)", sv.log(el))
        # The run still works after all that, and garbage sent during the run does not break it.
        self.assertEqual(request(sv.endpoint("swim"), envelope("start"))["type"], "ok")
        for k in range(6):
            for name in ("electric", "control"):
                with socket.create_connection(("127.0.0.1", sv.ports[name])) as raw:
                    raw.sendall(os.urandom(4096))
            time.sleep(0.3)
        self.assertEqual(sv.wait(sw), 0, sv.log(sw))
        self.assertEqual(read_json(os.path.join(out, "summary.json"))["end_reason"],
                         "time limit")
        self.assertEqual(sv.wait(el), 0)
        self.assertEqual(sv.wait(co), 0)

    def test_commands_pause_resume_stop(self):
        sv = self.services = Services(self, 27050, duration_s=60,
                                      extra=["network.autostart=false"])
        sv.serve("electric"), sv.serve("control")
        out = os.path.join(sv.tmp, "net")
        sw = sv.serve("swim", "--out", out, "--no-plot")
        swim = sv.endpoint("swim")
        wait_for(swim)
        t0 = time.time()
        while request(swim, envelope("status"))["state"] != "waiting":
            self.assertLess(time.time() - t0, 60)
            time.sleep(0.1)
        self.assertEqual(request(swim, envelope("pause"))["code"], "state")  # not running yet
        self.assertEqual(request(swim, envelope("start"))["type"], "ok")
        time.sleep(1.0)
        self.assertEqual(request(swim, envelope("pause"))["type"], "ok")
        t_paused = request(swim, envelope("status"))["t_s"]
        time.sleep(0.7)
        st = request(swim, envelope("status"))
        self.assertEqual(st["state"], "paused")
        self.assertEqual(st["t_s"], t_paused)  # simulated time stands still
        self.assertEqual(request(swim, envelope("resume"))["type"], "ok")
        time.sleep(0.7)
        self.assertGreater(request(swim, envelope("status"))["t_s"], t_paused)
        self.assertEqual(request(swim, envelope("stop"))["type"], "ok")
        self.assertEqual(sv.wait(sw), 0, sv.log(sw))
        summary = read_json(os.path.join(out, "summary.json"))
        self.assertEqual(summary["end_reason"], "stopped by command")

    def test_sigterm_flushes_the_outputs(self):
        sv = self.services = Services(self, 27060, duration_s=60)
        sv.serve("electric"), sv.serve("control")
        out = os.path.join(sv.tmp, "net")
        sw = sv.serve("swim", "--out", out, "--no-plot")
        wait_for(sv.endpoint("swim"))
        t0 = time.time()
        while (request(sv.endpoint("swim"), envelope("status"))["t_s"] < 1.0
               and time.time() - t0 < 60):
            time.sleep(0.1)
        sw.send_signal(signal.SIGTERM)
        self.assertEqual(sv.wait(sw), 128 + signal.SIGTERM, sv.log(sw))
        summary = read_json(os.path.join(out, "summary.json"))
        self.assertEqual(summary["end_reason"], "interrupted (SIGTERM)")
        rows = read_csv(os.path.join(out, "timeseries.csv"))
        self.assertGreaterEqual(float(rows[-1]["t_s"]), 0.9)
        self.assertEqual(summary["network"]["ticks"], len(rows))

    def test_remote_bind_needs_permission(self):
        r = subprocess.run([EFISH, "serve", "electric", DEFAULT, "--set",
                            "network.electric_endpoint=tcp://0.0.0.0:27071"],
                           capture_output=True, text=True)
        self.assertEqual(r.returncode, 1)
        self.assertEqual(r.stderr.count("\n"), 1, r.stderr)
        self.assertIn("network.allow_remote", r.stderr)

    def test_serve_all_in_realtime_is_paced_by_the_wall_clock(self):
        sv = self.services = Services(self, 27080, duration_s=3,
                                      extra=["network.clock=realtime"])
        out = os.path.join(sv.tmp, "net")
        t0 = time.time()
        p = sv.start([EFISH, "serve", "all", DEFAULT, "--out", out, "--no-plot",
                      *sv.set_args()], "all")
        self.assertEqual(sv.wait(p), 0, sv.log(p))
        summary = read_json(os.path.join(out, "summary.json"))
        self.assertEqual(summary["network"]["clock"], "realtime")
        # Paced: 3 s of simulated time cannot take less than ~3 s of wall time.
        self.assertGreaterEqual(summary["wall_time_s"], 2.9)
        self.assertGreaterEqual(time.time() - t0, 2.9)
        self.assertEqual(summary["network"]["ticks"], 61)
        ticks = read_csv(os.path.join(out, "network.csv"))
        self.assertEqual(len(ticks), 61)


if __name__ == "__main__":
    unittest.main()
