"""The networked framework as separate processes on loopback (docs/protocol.md).

Run by ctest (`net_services`, label integration) with EFISH_BIN and EFISH_SOURCE_DIR set.
Each test uses its own ports, so the file can run beside other tests. No test waits a fixed time
for a service: the services answer `ping` and `hello` as soon as they are bound, and the tests
wait for `hello` to say "ready" (or for the process to end); the long bounds below only turn a
hang into a failure. The ports (270xx) are below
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
import threading
import time
import unittest

import zmq

EFISH = os.environ.get("EFISH_BIN", "efish")
SCALE = int(os.environ.get("EFISH_TIMEOUT_SCALE", "1"))  # > 1 under the sanitizers
SRC = os.environ.get("EFISH_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
DEFAULT = os.path.join(SRC, "scenarios", "default.yaml")
CONTROLLER = os.path.join(SRC, "examples", "avoid_controller.py")
HANG_S = 500 * SCALE  # a process or a service taking longer is taken as hung (ctest: 600)
COARSE_3D = ["electric.model=3d", "electric.mesh_3d.robot_element_size_m=0.02",
             "electric.mesh_3d.electrode_element_size_m=0.008", "electric.mesh_3d.accuracy=0.04",
             "electric.mesh_3d.tank_element_size_m=0.1"]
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

    def wait(self, p, timeout=HANG_S):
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


def wait_for(endpoint, timeout_s=HANG_S):
    """Waits until the service at `endpoint` answers `ping` (it is bound)."""
    t0 = time.time()
    while time.time() - t0 < timeout_s:
        r = request(endpoint, envelope("ping"), timeout_ms=500)
        if r is not None:
            return r
    raise AssertionError(f"no service answered at {endpoint} within {timeout_s} s")


def wait_ready(endpoint, timeout_s=HANG_S):
    """Waits until the service's `hello` says "ready": true; returns the first `hello` reply."""
    t0 = time.time()
    first = None
    while time.time() - t0 < timeout_s:
        r = request(endpoint, envelope("hello"), timeout_ms=500)
        if r is not None:
            first = first or r
            if r.get("ready", True):
                return first
        time.sleep(0.05)
    raise AssertionError(f"the service at {endpoint} was not ready within {timeout_s} s")


def until(condition, process, what, timeout_s=HANG_S):
    """Polls `condition` until true; fails if `process` ends first or after `timeout_s`."""
    t0 = time.time()
    while not condition():
        if process.poll() is not None:
            raise AssertionError(f"the process ended (exit {process.returncode}) before {what}")
        if time.time() - t0 > timeout_s:
            raise AssertionError(f"not {what} within {timeout_s} s")
        time.sleep(0.05)


def swim_time(endpoint):
    st = request(endpoint, envelope("status"))
    return st["t_s"] if st else -1.0


class FakeController(threading.Thread):
    """A sensorimotor service written from docs/protocol.md alone, with a chosen fault:
    `mode` = ok (command and diagnostics), bare (the command only), wrong_seq (from the fourth
    sense on, a reply with another seq), wrong_t (a command for another time), bad_field (from
    the fourth sense on, a command whose frequency is a string), empty_digest (the command only,
    and a hello with "scenario_digest": "" as clients of the earlier protocol sent it)."""

    def __init__(self, endpoint, mode):
        super().__init__(daemon=True)
        self.mode, self.stop, self.senses = mode, False, 0
        self.sock = zmq.Context.instance().socket(zmq.REP)
        self.sock.setsockopt(zmq.LINGER, 0)
        self.sock.setsockopt(zmq.ZAP_DOMAIN, b"efish")
        self.sock.setsockopt(zmq.RCVTIMEO, 100)
        self.sock.bind(endpoint)

    def run(self):
        while not self.stop:
            try:
                msg = json.loads(self.sock.recv())
            except zmq.Again:
                continue
            seq, kind = msg.get("seq"), msg["type"]
            fields = {}
            if kind == "hello":
                kind, fields = "hello", {"service": "control", "scenario": "fake"}
                if self.mode == "empty_digest":
                    fields["scenario_digest"] = ""
            elif kind == "ping":
                kind = "pong"
            elif kind in ("reset", "shutdown"):
                kind = "ok"
            elif kind == "sense":
                self.senses += 1
                kind = "command"
                fields = {"t_s": msg["t_s"] + (0.5 if self.mode == "wrong_t" else 0.0),
                          "command": msg["gait"]}
                if self.mode == "ok":
                    fields["diagnostics"] = {"I_A": [0.0] * 5}
                if self.mode == "wrong_seq" and self.senses > 3:
                    seq = seq + 7
                if self.mode == "bad_field" and self.senses > 3:
                    fields["command"] = dict(msg["gait"], frequency_hz="fast")
            self.sock.send(envelope(kind, seq=seq, **fields))
            if kind == "ok" and msg["type"] == "shutdown":
                break
        self.sock.close()


class NetworkedRun(unittest.TestCase):
    def setUp(self):
        self.services = None

    def tearDown(self):
        if self.services:
            self.services.close()

    def assertSameRun(self, ref_dir, net_dir, tol=1e-9, min_rows=150):
        a, b = read_csv(os.path.join(ref_dir, "timeseries.csv")), read_csv(
            os.path.join(net_dir, "timeseries.csv"))
        self.assertEqual(len(a), len(b))
        self.assertGreater(len(a), min_rows)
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

    def test_lockstep_on_the_3d_model_reproduces_efish_run(self):
        # The 3-D model at a coarse mesh, closed loop; the services use the reference run's
        # 3-D free-space table (a table of the other model or mesh would be refused).
        sv = self.services = Services(self, 27210, duration_s=2.6, extra=COARSE_3D)
        # A coarse 3-D table for both runs (3 curvatures x 4 phases, not a run's 13 x 20: its
        # solves were most of the test's time), built from the resolved scenario they run.
        resolved = subprocess.run([EFISH, "run", "--check", DEFAULT, *sv.set_args()],
                                  capture_output=True, text=True)
        self.assertEqual(resolved.returncode, 0, resolved.stderr)
        scenario = os.path.join(sv.tmp, "coarse_3d.yaml")
        with open(scenario, "w") as f:
            f.write(resolved.stdout)
        table = os.path.join(sv.tmp, "fs_3d.csv")
        built = subprocess.run([EFISH, "table", "free-space", "--scenario", scenario,
                                "--alphas", "-60:60:3", "--samples", "4", "--out", table],
                               capture_output=True, text=True)
        self.assertEqual(built.returncode, 0, built.stderr)
        sv.sets.append("control.free_space_table=" + table)
        ref = os.path.join(sv.tmp, "ref")
        sv.run_inprocess(ref)
        el, co = sv.serve("electric"), sv.serve("control")
        out = os.path.join(sv.tmp, "net")
        sw = sv.serve("swim", "--out", out, "--no-plot")
        self.assertEqual(sv.wait(sw), 0, sv.log(sw))
        self.assertEqual(sv.wait(el), 0, sv.log(el))
        self.assertEqual(sv.wait(co), 0, sv.log(co))
        rows = self.assertSameRun(ref, out, min_rows=50)
        # The looming law read the 3-D currents from its second period on (c_f: their change).
        self.assertGreater(max(abs(float(r["c_f"])) for r in rows), 1e-4)
        sa = read_json(os.path.join(ref, "summary.json"))
        sb = read_json(os.path.join(out, "summary.json"))
        for key in ("model", "elements", "current_error_estimate_relative",
                    "current_error_estimate_elements"):
            self.assertEqual(sa[key], sb[key], key)
        self.assertEqual(sb["model"], "3d")
        with open(os.path.join(out, "scene.json")) as f:
            self.assertIn("robot_outlines", json.load(f))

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
        until(lambda: swim_time(sv.endpoint("swim")) > 2.0, sw, "2 s simulated")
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
        # The reuse step (~2x real time, against ~50x for the fast one) keeps the 60 s run
        # going for tens of seconds, past the garbage rounds below, however fast the machine.
        sv = self.services = Services(self, 27040, duration_s=60,
                                      extra=["network.autostart=false", "electric.step=reuse"])
        el, co = sv.serve("electric"), sv.serve("control")
        out = os.path.join(sv.tmp, "net")
        sw = sv.serve("swim", "--out", out, "--no-plot")
        for name in ("electric", "control", "swim"):
            ep = sv.endpoint(name)
            wait_ready(ep)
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
        # The run is long (60 s simulated on the reuse step) and is stopped by command once the
        # garbage is sent: a run that ended first would close the services under the test's
        # connections (the fast step grew fast enough for a 60 s run to end within the rounds).
        swim = sv.endpoint("swim")
        self.assertEqual(request(swim, envelope("start"))["type"], "ok")
        for k in range(6):
            for name in ("electric", "control"):
                with socket.create_connection(("127.0.0.1", sv.ports[name])) as raw:
                    raw.sendall(os.urandom(4096))
            time.sleep(0.3)
        t_before = swim_time(swim)
        until(lambda: swim_time(swim) > t_before + 0.1, sw, "the run advancing after garbage")
        self.assertEqual(request(swim, envelope("status"))["state"], "running")
        self.assertEqual(request(swim, envelope("stop"))["type"], "ok")
        self.assertEqual(sv.wait(sw), 0, sv.log(sw))
        self.assertEqual(read_json(os.path.join(out, "summary.json"))["end_reason"],
                         "stopped by command")
        rows = read_csv(os.path.join(out, "timeseries.csv"))
        self.assertGreater(float(rows[-1]["t_s"]), t_before)
        self.assertTrue(all(len(r) == len(rows[0]) for r in rows))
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
        until(lambda: request(swim, envelope("status"))["state"] == "waiting", sw, "waiting")
        self.assertEqual(request(swim, envelope("pause"))["code"], "state")  # not running yet
        # resume is for a paused run: before start it is refused and the run does not start.
        r = request(swim, envelope("resume", seq=41))
        self.assertEqual((r["type"], r["code"], r["seq"]), ("error", "state", 41))
        self.assertIn("send start", r["message"])
        self.assertEqual(request(swim, envelope("status"))["state"], "waiting")
        self.assertEqual(request(swim, envelope("start"))["type"], "ok")
        until(lambda: swim_time(swim) > 0.5, sw, "0.5 s simulated")
        self.assertEqual(request(swim, envelope("start"))["code"], "state")  # already running
        self.assertEqual(request(swim, envelope("pause"))["type"], "ok")
        t_paused = request(swim, envelope("status"))["t_s"]
        time.sleep(0.7)
        st = request(swim, envelope("status"))
        self.assertEqual(st["state"], "paused")
        self.assertEqual(st["t_s"], t_paused)  # simulated time stands still
        self.assertEqual(request(swim, envelope("resume"))["type"], "ok")
        until(lambda: swim_time(swim) > t_paused, sw, "running again after resume")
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
        until(lambda: swim_time(sv.endpoint("swim")) >= 1.0, sw, "1 s simulated")
        sw.send_signal(signal.SIGTERM)
        self.assertEqual(sv.wait(sw), 128 + signal.SIGTERM, sv.log(sw))
        summary = read_json(os.path.join(out, "summary.json"))
        self.assertEqual(summary["end_reason"], "interrupted (SIGTERM)")
        rows = read_csv(os.path.join(out, "timeseries.csv"))
        self.assertGreaterEqual(float(rows[-1]["t_s"]), 0.9)
        self.assertEqual(summary["network"]["ticks"], len(rows))

    def test_the_electric_service_answers_while_preparing_and_serves_requests_as_sent(self):
        # A finer mesh than the default, so that the preparation (meshing, factoring the scene,
        # the warm-up solve) takes seconds: the service answers meanwhile.
        sv = self.services = Services(self, 27100, extra=["electric.element_size_m=0.004"])
        el = sv.serve("electric")
        ep = sv.endpoint("electric")
        wait_for(ep)
        first = request(ep, envelope("hello", seq=1))
        self.assertEqual((first["type"], first["service"], first["seq"]), ("hello", "electric", 1))
        self.assertFalse(first["ready"], "the preparation ended before the first hello")
        body = {"t_s": 0.0, "nose": [-0.6, 0.0, 0.0], "q_rad": [0.0, 0.0],
                "alpha_body_rad": 0.0}
        early = request(ep, envelope("solve", seq=2, body=body))
        self.assertEqual((early["type"], early["code"], early["seq"]), ("error", "not_ready", 2))
        wait_ready(ep)
        self.assertIn("electric: ready", sv.log(el))
        # The same request again (a resend) gets the very same reply; the same seq with another
        # body is another request and is solved.
        solve = envelope("solve", seq=5, body=body)
        a, again = request(ep, solve), request(ep, solve)
        self.assertEqual(a["type"], "currents", a)
        self.assertEqual(a, again)
        moved = dict(body, nose=[-0.5, 0.05, 0.1])
        b = request(ep, envelope("solve", seq=5, body=moved))
        self.assertEqual(b["type"], "currents")
        self.assertNotEqual(a["currents"]["I_A"], b["currents"]["I_A"])
        # Error replies copy a readable seq, even from a message of another version.
        v = request(ep, json.dumps({"protocol": "efish", "version": 2, "type": "solve",
                                    "seq": 9}).encode())
        self.assertEqual((v["code"], v["seq"]), ("version", 9))
        # The bodies `efish currents` refuses.
        out = request(ep, envelope("solve", seq=10, body=dict(body, nose=[1.5, 0.0, 0.0])))
        self.assertEqual((out["code"], out["seq"]), ("bad_field", 10), out)
        self.assertIn("not inside the tank", out["message"])
        bent = request(ep, envelope("solve", seq=11, body=dict(body, q_rad=[0.0, 2.0])))
        self.assertEqual(bent["code"], "bad_field", bent)
        self.assertIn("q2 = 114.", bent["message"])
        self.assertEqual(request(ep, envelope("shutdown"))["type"], "ok")
        self.assertEqual(sv.wait(el), 0, sv.log(el))

    def test_services_of_another_scenario_are_refused_unless_allowed(self):
        sv = self.services = Services(self, 27110, duration_s=0.5)
        el, co = sv.serve("electric"), sv.serve("control")
        other = ["--set", "water.conductivity_S_m=0.05", "--no-plot"]
        ok = sv.serve("swim", "--out", os.path.join(sv.tmp, "allowed"), "--keep-peers", *other,
                      "--set", "network.allow_other_scenarios=true")
        self.assertEqual(sv.wait(ok), 0, sv.log(ok))
        sw = sv.serve("swim", "--out", os.path.join(sv.tmp, "refused"), *other)
        self.assertEqual(sv.wait(sw), 5, sv.log(sw))
        self.assertIn("runs another scenario", sv.log(sw))
        self.assertIn("network.allow_other_scenarios", sv.log(sw))
        self.assertEqual(sv.wait(el), 0)  # told to shut down
        self.assertEqual(sv.wait(co), 0)

    def test_controllers_written_from_the_docs(self):
        sv = self.services = Services(self, 27120, duration_s=1.0)
        el = sv.serve("electric")
        results = {}
        for k, mode in enumerate(("bare", "wrong_seq", "wrong_t", "bad_field", "empty_digest")):
            # A port per controller: a closed ZeroMQ socket frees its port asynchronously.
            endpoint = f"tcp://127.0.0.1:{27130 + k}"
            fake = FakeController(endpoint, mode)
            fake.start()
            out = os.path.join(sv.tmp, mode)
            sw = sv.serve("swim", "--out", out, "--no-plot", "--keep-peers",
                          "--set", f"network.control_endpoint={endpoint}")
            results[mode] = (sv.wait(sw), sv.log(sw), out)
            fake.stop = True
            fake.join()
        code, log, out = results["bare"]
        self.assertEqual(code, 0, log)
        rows = read_csv(os.path.join(out, "timeseries.csv"))
        # No diagnostics from the controller: the raw currents are still recorded.
        self.assertTrue(all(math.isfinite(float(r["I1_A"])) for r in rows), rows[0])
        self.assertTrue(all(math.isnan(float(r["Ibar1_A"])) for r in rows))
        # An empty digest is an absent one (docs/protocol.md), not another scenario.
        code, log, _ = results["empty_digest"]
        self.assertEqual(code, 0, log)
        code, log, _ = results["wrong_seq"]
        self.assertEqual(code, 5, log)
        self.assertIn("with seq", log)
        code, log, _ = results["wrong_t"]
        self.assertEqual(code, 5, log)
        self.assertIn("command.t_s must copy sense.t_s", log)
        code, log, out = results["bad_field"]
        self.assertEqual(code, 5, log)
        self.assertIn("command.frequency_hz: expected a finite number", log)
        self.assertTrue(os.path.exists(os.path.join(out, "summary.json")))  # outputs so far
        self.assertEqual(request(sv.endpoint("electric"), envelope("shutdown"))["type"], "ok")
        self.assertEqual(sv.wait(el), 0)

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
