#!/usr/bin/env python3
"""Cold default plans of the 60 mm disc and fly-10 at 60 mm over HTTP, per search.mode.

Starts graspd (2 workers, a one-entry results cache and no similar-part cache, so that the
requests, sent in turn, always miss) on a free loopback port, reads fly-10's outline at 60 mm
from a first image plan (its image.polygon), then sends ROUNDS rounds of the four requests (disc
and fly-10, each with search.mode "fast" and "exhaustive"), one at a time, and prints per request
the median and the spread of the answer's timing_ms.total (inside graspd) and of the wall time
over loopback (the client's).

  bench/plan_times.py [--graspd build/release/server/graspd] [--rounds 5] [--mpeg7 DIR]
"""
import argparse
import base64
import json
import math
import os
import statistics
import subprocess
import sys
import time
import urllib.request

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tests", "integration"))
from graspd_proc import read_listen_port  # noqa: E402


def post(port, body):
    req = urllib.request.Request(f"http://127.0.0.1:{port}/v1/grasps", json.dumps(body).encode(),
                                 {"Content-Type": "application/json"})
    t0 = time.perf_counter()
    with urllib.request.urlopen(req, timeout=120) as r:
        answer = json.loads(r.read())
    return answer, 1e3 * (time.perf_counter() - t0)


def wait_ready(port, timeout=30):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/readyz", timeout=5) as r:
                if r.status == 200:
                    return
        except OSError:
            pass
        time.sleep(0.05)  # polling interval of a readiness wait
    raise SystemExit("plan_times: graspd not ready")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--graspd", default=os.path.join(ROOT, "build/release/server/graspd"))
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--mpeg7", default=os.path.join(ROOT, "..", "shared", "data", "mpeg7"))
    a = ap.parse_args()
    env = {k: v for k, v in os.environ.items() if not k.startswith("GRASPD_")}
    proc = subprocess.Popen([a.graspd, "--host", "127.0.0.1", "--port", "0", "--workers", "2",
                             "--cache-entries", "1", "--similar-cache", "off"], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, env=env)
    try:
        port, line = read_listen_port(proc, timeout=20)
        if port is None:
            raise SystemExit(f"plan_times: graspd did not say where it listens: {line!r}")
        wait_ready(port)
        disc = [[30 * math.cos(2 * math.pi * k / 256), 30 * math.sin(2 * math.pi * k / 256)]
                for k in range(256)]
        objects = {"disc_60": disc}
        fly = os.path.join(a.mpeg7, "fly-10.png")
        if os.path.exists(fly):
            with open(fly, "rb") as f:
                png = base64.b64encode(f.read()).decode()
            first, _ = post(port, {"object": {"image": png, "fit_mm": 60},
                                   "search": {"step_deg": 30}})
            objects["fly-10_60"] = first["image"]["polygon"]
        times = {}
        for _ in range(a.rounds):
            for name, poly in objects.items():
                for mode in ("fast", "exhaustive"):
                    answer, wall = post(port, {"object": {"polygon": poly}, "search": {"mode": mode}})
                    assert answer["cache"] == "miss", answer["cache"]
                    t = times.setdefault((name, mode), {"total": [], "wall": [], "q": set()})
                    t["total"].append(answer["timing_ms"]["total"])
                    t["wall"].append(wall)
                    t["q"].add((round(answer["best"]["q_robust"], 4), round(answer["best"]["q"], 4)))
        print(f"| object | mode | timing_ms.total median (min-max) | over HTTP median (min-max) | best q_robust, Q |")
        print("|---|---|---:|---:|---|")
        for (name, mode), t in times.items():
            tot, wall = t["total"], t["wall"]
            print(f"| {name} | {mode} | {statistics.median(tot):.1f} ({min(tot):.1f}-{max(tot):.1f}) | "
                  f"{statistics.median(wall):.1f} ({min(wall):.1f}-{max(wall):.1f}) | "
                  f"{', '.join(f'{r:.4f} {q:.4f}' for r, q in sorted(t['q']))} |")
    finally:
        proc.terminate()
        proc.wait(timeout=30)


if __name__ == "__main__":
    main()
