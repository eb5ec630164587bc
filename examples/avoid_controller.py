#!/usr/bin/python3
"""An external sensorimotor controller for efish, in Python (docs/protocol.md, docs/examples.md).

It replaces `efish serve control`: it listens where the scenario's `network.control_endpoint`
says, answers the swimming service's `sense` requests with a gait command, and implements the
same avoidance laws as lib/control (period means of the currents, curvature correction with the
free-space table, alpha = beta_alpha atan2(c_f, c_h)): `--law looming` (default, as in
scenarios/default.yaml: contrast front term against the means one period earlier, only a drop
steers, turns held one period) or `--law start` (deviation front term against the first period,
the library's defaults). Needs only python3-zmq (a Debian package).

    efish table free-space --scenario S.yaml --out table.csv   # or use out/<run>/free_space.csv
    efish serve electric S.yaml &
    examples/avoid_controller.py --table table.csv &
    efish serve swim S.yaml --out out/python
"""
import argparse
import bisect
import csv
import json
import math
import sys

import zmq

PROTOCOL, VERSION = "efish", 1


class PeriodMean:
    """Mean over the last period 1/nu of samples at increasing times: cumulative trapezoid, the
    window start interpolated linearly within its sample interval (as control::PeriodMean)."""

    def __init__(self, keep_s=25.0):
        self.t, self.v, self.s = [], [], []
        self.keep_s = keep_s

    def add(self, t, values):
        if self.t:
            if not t > self.t[-1]:
                raise ValueError("sample times must increase")
            dt = t - self.t[-1]
            self.s.append([s + 0.5 * dt * (a + b) for s, a, b in zip(self.s[-1], values, self.v[-1])])
        else:
            self.s.append([0.0] * len(values))
        self.t.append(t)
        self.v.append(list(values))
        while self.t[-1] - self.t[0] > self.keep_s:  # bounded memory
            del self.t[0], self.v[0], self.s[0]

    def full(self, nu):
        return len(self.t) >= 2 and self.t[-1] - self.t[0] >= 1.0 / nu - 1e-12

    def mean(self, nu):
        if len(self.t) == 1:
            return list(self.v[0])
        start = max(self.t[-1] - 1.0 / nu, self.t[0])
        hi = min(max(bisect.bisect_right(self.t, start), 1), len(self.t) - 1)
        lo = hi - 1
        h = self.t[hi] - self.t[lo]
        tau = min(max(start - self.t[lo], 0.0), h)
        span = self.t[-1] - start
        out = []
        for i in range(len(self.v[-1])):
            a, b = self.v[lo][i], self.v[hi][i]
            i_start = a + (b - a) * tau / h
            s_start = self.s[lo][i] + 0.5 * tau * (a + i_start)
            out.append((self.s[-1][i] - s_start) / span if span > 0 else self.v[-1][i])
        return out


def load_table(path):
    """Free-space table CSV (alpha_deg, I1_A..I5_A; '#' comment lines), as efish writes it."""
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    header, body = rows[0], rows[1:]
    need = ["alpha_deg"] + [f"I{i}_A" for i in range(1, 6)]
    missing = [c for c in need if c not in header]
    if missing:
        sys.exit(f"{path}: missing column(s) {', '.join(missing)}")
    idx = [header.index(c) for c in need]
    alphas = [float(r[idx[0]]) * math.pi / 180 for r in body]
    means = [[float(r[k]) for k in idx[1:]] for r in body]
    return alphas, means


def table_at(table, a):
    alphas, means = table
    if len(alphas) == 1 or a <= alphas[0]:
        return means[0]
    if a >= alphas[-1]:
        return means[-1]
    k = bisect.bisect_right(alphas, a) - 1
    f = (a - alphas[k]) / (alphas[k + 1] - alphas[k])
    return [(1 - f) * x + f * y for x, y in zip(means[k], means[k + 1])]


class Controller:
    def __init__(self, args):
        self.args = args
        self.table = load_table(args.table) if args.table else None
        self.reset()

    def reset(self):
        self.means, self.curvature = PeriodMean(), PeriodMean()
        self.baseline = None
        self.history = []  # (t, corrected means), for the looming law's reference
        self.turn_sign, self.held_alpha, self.last_active_t = 0, 0.0, 0.0
        self.diag = {"I_A": None, "Ibar_A": None, "Ic_A": None, "c_f": 0.0, "c_h": 0.0}
        self.alpha = 0.0

    def sense(self, msg):
        gait = dict(msg["gait"])  # the command the robot's CPG follows now
        nu = gait["frequency_hz"]
        cur = msg.get("currents")
        if cur is not None:
            I = cur["I_A"]
            self.means.add(cur["t_s"], I)
            self.curvature.add(cur["t_s"], [cur["alpha_body_rad"]])
            Ibar = self.means.mean(nu)
            Ic = Ibar
            if self.table:  # I^c = Ibar - Ibar_inf(alpha) + Ibar_inf(0)
                at, zero = table_at(self.table, self.curvature.mean(nu)[0]), table_at(self.table, 0.0)
                Ic = [m - a + z for m, a, z in zip(Ibar, at, zero)]
            a = self.args
            if a.law == "start" and self.baseline is None and self.means.full(nu):
                self.baseline = Ic
            if a.law == "looming":  # reference: the latest full-period mean >= one period old
                self.baseline = None
                if self.means.full(nu):
                    self.history.append((cur["t_s"], Ic))
                    t_ref = cur["t_s"] - 1.0 / nu + 1e-9
                    while len(self.history) > 1 and self.history[1][0] <= t_ref:
                        del self.history[0]
                    if self.history[0][0] <= t_ref:
                        self.baseline = self.history[0][1]
            c_f = c_h = 0.0
            self.alpha = 0.0
            if self.baseline is not None:
                ref = self.baseline
                c_f = a.beta_f * (Ic[0] - Ic[2])
                if a.law == "looming":  # front/side contrast; only its drop steers
                    r, r_ref = 2 * Ic[1] / (Ic[0] + Ic[2]), 2 * ref[1] / (ref[0] + ref[2])
                    c_h = a.beta_h * ref[1] * max(0.0, r_ref - r)
                else:
                    c_h = a.beta_h * (ref[1] - Ic[1])
                if math.hypot(c_f, c_h) >= a.dead_zone:
                    lim = a.max_curvature_deg * math.pi / 180.0
                    self.alpha = min(max(a.beta_alpha * math.atan2(c_f, c_h), -lim), lim)
            if a.hold_turn_periods > 0:  # a turn keeps its side, and is held after it fades
                if self.alpha != 0.0:
                    if self.turn_sign == 0:
                        self.turn_sign = 1 if self.alpha > 0 else -1
                    self.alpha = self.turn_sign * abs(self.alpha)
                    self.held_alpha, self.last_active_t = self.alpha, cur["t_s"]
                elif self.turn_sign != 0 and cur["t_s"] - self.last_active_t < a.hold_turn_periods / nu:
                    self.alpha = self.held_alpha
                else:
                    self.turn_sign = 0
            self.diag = {"I_A": I, "Ibar_A": Ibar, "Ic_A": Ic, "c_f": c_f, "c_h": c_h}
        gait["curvature_rad"] = self.alpha
        return {"command": gait, "diagnostics": self.diag, "t_s": msg["t_s"]}


last = {"key": None, "text": None}  # the last reply, for a resent request (same seq and type)


def reply(sock, type_, seq, **fields):
    text = json.dumps({"protocol": PROTOCOL, "version": VERSION, "type": type_, "seq": seq,
                       **fields})
    sock.send_string(text)
    return text


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--endpoint", default="tcp://127.0.0.1:5602", help="where to listen")
    p.add_argument("--table", help="free-space table CSV (no curvature correction without it)")
    p.add_argument("--law", choices=["looming", "start"], default="looming",
                   help="looming: as scenarios/default.yaml; start: the library's default law")
    p.add_argument("--beta-f", dest="beta_f", type=float, default=1000.0)
    p.add_argument("--beta-h", dest="beta_h", type=float, help="default -14000 looming, -1000 start")
    p.add_argument("--beta-alpha", dest="beta_alpha", type=float, default=0.25)
    p.add_argument("--dead-zone", dest="dead_zone", type=float, help="default 0.05 looming, 0.1 start")
    p.add_argument("--max-curvature-deg", dest="max_curvature_deg", type=float,
                   help="default 60 looming, 30 start")
    p.add_argument("--hold-turn-periods", dest="hold_turn_periods", type=float,
                   help="default 1 looming, 0 start")
    args = p.parse_args()
    looming = args.law == "looming"
    for key, value in (("beta_h", -14000.0 if looming else -1000.0),
                       ("dead_zone", 0.05 if looming else 0.1),
                       ("max_curvature_deg", 60.0 if looming else 30.0),
                       ("hold_turn_periods", 1.0 if looming else 0.0)):
        if getattr(args, key) is None:
            setattr(args, key, value)

    ctl = Controller(args)
    sock = zmq.Context().socket(zmq.REP)
    sock.setsockopt(zmq.LINGER, 0)
    # ZMTP 3 peers only: raw bytes on the port are then never read as (legacy-framed) requests.
    sock.setsockopt(zmq.ZAP_DOMAIN, b"efish")
    sock.bind(args.endpoint)
    print(f"avoid_controller: listening on {args.endpoint}", file=sys.stderr, flush=True)
    while True:
        raw = sock.recv()
        try:
            msg = json.loads(raw)
            seq = msg.get("seq")
            key = (seq, msg.get("type"))
            if seq is not None and key == last["key"]:
                sock.send_string(last["text"])  # answered already: same reply, no second update
            elif msg.get("protocol") != PROTOCOL or msg.get("version") != VERSION:
                reply(sock, "error", seq, code="version", message="expected efish protocol 1")
            elif msg["type"] == "hello":
                reply(sock, "hello", seq, service="control", scenario="python example")
            elif msg["type"] == "ping":
                reply(sock, "pong", seq)
            elif msg["type"] == "reset":
                ctl.reset()
                reply(sock, "ok", seq)
            elif msg["type"] == "sense":
                last["text"], last["key"] = reply(sock, "command", seq, **ctl.sense(msg)), key
            elif msg["type"] == "shutdown":
                reply(sock, "ok", seq)
                return
            else:
                reply(sock, "error", seq, code="unknown_type", message=f"not served: {msg['type']}")
        except (ValueError, KeyError, TypeError, AttributeError) as e:
            reply(sock, "error", None, code="malformed", message=str(e))


if __name__ == "__main__":
    main()
