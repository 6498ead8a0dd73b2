#!/usr/bin/env python3
"""Lints the OpenAPI document graspd serves with Redocly's recommended rules (redocly.yaml).

Starts graspd on an ephemeral loopback port, fetches GET /openapi.json, writes it to a temporary
file and runs this folder's pinned @redocly/cli (`npm ci` here, scripts/install-deps does it) on
it. Fails on any error or warning, or when graspd does not serve the document.

    tests/openapi/lint_served.py --graspd build/release/server/graspd
"""

import argparse
import http.client
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "integration"))
from graspd_proc import read_listen_port  # noqa: E402


def fetch_openapi(graspd):
    proc = subprocess.Popen([graspd, "--host", "127.0.0.1", "--port", "0", "--workers", "1"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        port, line = read_listen_port(proc, timeout=20)
        if port is None:
            proc.kill()
            sys.exit(f"lint_served: graspd did not start: {line!r} {proc.stderr.read()!r}")
        conn = http.client.HTTPConnection("127.0.0.1", port, timeout=20)
        conn.request("GET", "/openapi.json")
        r = conn.getresponse()
        body = r.read()
        if r.status != 200 or not r.getheader("Content-Type", "").startswith("application/json"):
            sys.exit(f"lint_served: GET /openapi.json answered {r.status} {r.getheader('Content-Type')}")
        return body
    finally:
        if proc.poll() is None:
            proc.terminate()
            proc.wait(timeout=30)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--graspd", required=True)
    a = ap.parse_args()
    cli = os.path.join(HERE, "node_modules", "@redocly", "cli", "bin", "cli.js")
    if not os.path.exists(cli):
        sys.exit(f"lint_served: {cli} is missing: run scripts/install-deps (npm ci in tests/openapi)")
    body = fetch_openapi(a.graspd)
    env = dict(os.environ, REDOCLY_TELEMETRY="off", REDOCLY_SUPPRESS_UPDATE_NOTICE="true")
    with tempfile.TemporaryDirectory() as tmp:
        doc = os.path.join(tmp, "openapi.json")
        with open(doc, "wb") as f:
            f.write(body)
        # --max-problems: list every finding; warnings fail the run like errors.
        p = subprocess.run(["node", cli, "lint", doc, "--config", os.path.join(HERE, "redocly.yaml"),
                            "--format=stylish", "--max-problems=1000"],
                           env=env, cwd=tmp, capture_output=True, text=True, timeout=120)
    out = p.stdout + p.stderr
    print(out)
    if p.returncode != 0:
        sys.exit("lint_served: redocly lint found errors")
    if "warning" in p.stdout or "You have" in out:
        sys.exit("lint_served: redocly lint found warnings (the document must lint clean)")
    print("lint_served: the served /openapi.json lints with 0 errors and 0 warnings")


if __name__ == "__main__":
    main()
