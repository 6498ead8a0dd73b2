#!/usr/bin/env python3
"""Resident memory of graspd over many distinct plans (target: <= 150 MB after 10,000).

Starts graspd (default cache limits) on a free loopback port, sends N plans of distinct random
star-shaped contours (24 vertices, 50-66 mm across, seeded: the same run every time) with the
default search (360 angles), C at a time, samples VmRSS from /proc every STEP plans, prints a
Markdown table and stops graspd with SIGTERM.

    bench/rss_plans.py [--plans 10000] [--concurrency 2] [--step 1000] [--graspd build/release/server/graspd]
"""

import argparse
import http.client
import json
import math
import os
import random
import subprocess
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "tests", "integration"))
from graspd_proc import read_listen_port  # noqa: E402


def contour(k):
    rng = random.Random(k)
    pts = []
    for i in range(24):
        a = 2 * math.pi * i / 24
        r = 28 * rng.uniform(0.9, 1.18)
        pts.append([round(r * math.cos(a), 4), round(r * math.sin(a), 4)])
    return {"object": {"polygon": pts}}


def rss_kb(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return -1


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--plans", type=int, default=10000)
    ap.add_argument("--concurrency", type=int, default=2)
    ap.add_argument("--step", type=int, default=1000)
    ap.add_argument("--graspd", default="build/release/server/graspd")
    a = ap.parse_args()
    proc = subprocess.Popen([a.graspd, "--host", "127.0.0.1", "--port", "0"],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    try:
        port, line = read_listen_port(proc, 30)
        if port is None:
            sys.exit(f"rss_plans: graspd did not start: {line!r}")
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            try:
                c = http.client.HTTPConnection("127.0.0.1", port, timeout=5)
                c.request("GET", "/readyz")
                if c.getresponse().status == 200:
                    break
            except OSError:
                pass
            time.sleep(0.05)
        else:
            sys.exit("rss_plans: graspd never became ready")
        next_k, lock, errors, statuses = [0], threading.Lock(), [], {}

        def worker():
            conn = http.client.HTTPConnection("127.0.0.1", port, timeout=120)
            while True:
                with lock:
                    k = next_k[0]
                    if k >= a.plans:
                        return
                    next_k[0] += 1
                body = json.dumps(contour(k))
                conn.request("POST", "/v1/grasps", body, {"Content-Type": "application/json"})
                r = conn.getresponse()
                r.read()
                with lock:
                    statuses[r.status] = statuses.get(r.status, 0) + 1
                    if r.status != 200:
                        errors.append((k, r.status))

        rows = [(0, rss_kb(proc.pid), 0.0)]
        t0 = time.monotonic()
        threads = [threading.Thread(target=worker) for _ in range(a.concurrency)]
        for t in threads:
            t.start()
        mark = a.step
        while any(t.is_alive() for t in threads):
            time.sleep(0.2)
            with lock:
                done = sum(statuses.values())
            while done >= mark:
                rows.append((mark, rss_kb(proc.pid), time.monotonic() - t0))
                mark += a.step
        for t in threads:
            t.join()
        if rows[-1][0] != a.plans:
            rows.append((a.plans, rss_kb(proc.pid), time.monotonic() - t0))
        print(f"| plans | VmRSS (MB) | elapsed (s) |\n|---|---|---|")
        for n, kb, s in rows:
            print(f"| {n} | {kb / 1024:.1f} | {s:.0f} |")
        print(f"statuses: {statuses}; plans/s {a.plans / (time.monotonic() - t0):.1f}")
        return 1 if errors else 0
    finally:
        proc.terminate()
        proc.wait(timeout=60)


if __name__ == "__main__":
    sys.exit(main())
