#!/usr/bin/env python3
"""The compose topology without a Docker engine: two graspd behind nginx, all on loopback.

Starts two graspd (--port 0, the port read from "graspd listening on 127.0.0.1:PORT", /readyz
awaited), writes a loopback copy of docker/nginx.conf (upstream = the two ports, listen on a free
port, pid, logs and temp paths in a temporary folder), checks it with `nginx -t`, runs nginx in
the foreground, then:
  - e2e_test.py with GRASPD_URL = nginx passes, and both replicas served part of it;
  - X-Request-Id is passed through nginx both ways (the client's, or nginx's own when absent);
  - with one graspd killed (SIGKILL), GETs and POSTs through nginx still succeed;
everything it started is stopped at the end, also when a check fails.
Exit 77 (ctest: skipped) only when /usr/sbin/nginx is missing (scripts/install-deps installs it).
Python 3 standard library only.
"""

import argparse
import http.client
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from graspd_proc import read_listen_port

NGINX = "/usr/sbin/nginx"
HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
FAILURES = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        FAILURES.append(what)
    return cond


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def request(port, method, path, body=None, headers=None, timeout=60):
    c = http.client.HTTPConnection("127.0.0.1", port, timeout=timeout)
    try:
        c.request(method, path, body=body, headers=headers or {})
        r = c.getresponse()
        return r.status, dict((k.lower(), v) for k, v in r.getheaders()), r.read()
    finally:
        c.close()


class Graspd:
    def __init__(self, binary, tmp, name):
        self.log_path = Path(tmp, f"graspd-{name}.log")
        self.log = open(self.log_path, "wb")
        env = {k: v for k, v in os.environ.items() if not k.startswith("GRASPD_")}
        self.proc = subprocess.Popen([binary, "--host", "127.0.0.1", "--port", "0", "--workers", "1"],
                                     stdout=subprocess.PIPE, stderr=self.log, env=env)
        self.port = self._read_port(20)

    def _read_port(self, timeout):
        port, line = read_listen_port(self.proc, timeout)
        if port is None:
            raise RuntimeError(f"no listening line from graspd, got {line!r}; log:\n{self.log_text()}")
        return port

    def wait_ready(self, timeout=30):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                if request(self.port, "GET", "/readyz", timeout=5)[0] == 200:
                    return
            except OSError:
                pass
            time.sleep(0.05)  # polling interval of a readiness wait
        raise RuntimeError(f"graspd on {self.port} not ready in {timeout} s:\n{self.log_text()}")

    def log_text(self):
        return self.log_path.read_text(errors="replace")

    def stop(self, sig=signal.SIGTERM):
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.log.close()
        return self.proc.returncode


def loopback_conf(template, tmp, ports, listen):
    """docker/nginx.conf with only addresses and paths changed for a run on loopback."""
    text = template
    subs = [
        (r"server graspd-a:8080", f"server 127.0.0.1:{ports[0]}"),
        (r"server graspd-b:8080", f"server 127.0.0.1:{ports[1]}"),
        (r"listen 8080;", f"listen 127.0.0.1:{listen};"),
        (r"pid /tmp/nginx\.pid;", f"pid {tmp}/nginx.pid;"),
        (r"error_log /dev/stderr", f"error_log {tmp}/error.log"),
        (r"access_log /dev/stdout;", f"access_log {tmp}/access.log;"),
        (r"/tmp/nginx-", f"{tmp}/nginx-"),
    ]
    for pattern, repl in subs:
        text, n = re.subn(pattern, repl, text)
        if n == 0:
            raise RuntimeError(f"docker/nginx.conf no longer has {pattern!r}: update topology_test.py")
    return text


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--graspd", required=True)
    p.add_argument("--graspctl", required=True)
    p.add_argument("--examples", default=str(ROOT / "examples"))
    p.add_argument("--openapi", default=str(ROOT / "server" / "openapi.json"))
    p.add_argument("--nginx-conf", default=str(ROOT / "docker" / "nginx.conf"))
    args = p.parse_args()
    if not os.access(NGINX, os.X_OK):
        print(f"SKIP: {NGINX} is missing (scripts/install-deps installs Debian's nginx)")
        return 77

    tmp = tempfile.mkdtemp(prefix="graspd-topology-")
    os.chmod(tmp, 0o755)  # nginx workers (nobody when started as root) write temp files here
    replicas, nginx = [], None
    try:
        replicas = [Graspd(args.graspd, tmp, "a"), Graspd(args.graspd, tmp, "b")]
        for g in replicas:
            g.wait_ready()
        listen = free_port()
        conf = Path(tmp, "nginx.conf")
        conf.write_text(loopback_conf(Path(args.nginx_conf).read_text(), tmp, [g.port for g in replicas], listen))
        base_cmd = [NGINX, "-p", tmp, "-e", f"{tmp}/error.log", "-c", str(conf)]
        t = subprocess.run(base_cmd + ["-t"], capture_output=True, text=True, timeout=30)
        if not check(t.returncode == 0, "nginx -t accepts docker/nginx.conf (loopback copy)"):
            print(t.stderr)
            return 1
        nginx = subprocess.Popen(base_cmd + ["-g", "daemon off;"], stdout=subprocess.DEVNULL,
                                 stderr=open(Path(tmp, "nginx.stderr"), "wb"))
        deadline = time.monotonic() + 20
        while True:
            try:
                if request(listen, "GET", "/readyz", timeout=5)[0] == 200:
                    break
            except OSError:
                pass
            if nginx.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError("nginx did not answer /readyz:\n" + Path(tmp, "error.log").read_text())
            time.sleep(0.05)
        nginx_url = f"http://127.0.0.1:{listen}"
        print(f"graspd on {replicas[0].port} and {replicas[1].port}, nginx on {listen}", flush=True)

        # 1. The end-to-end suite through nginx.
        env = dict(os.environ, GRASPD_URL=nginx_url)
        env.pop("GRASPD_API_TOKEN", None)
        e2e = subprocess.run([sys.executable, str(HERE / "e2e_test.py"), "--graspctl", args.graspctl,
                              "--examples", args.examples, "--openapi", args.openapi],
                             env=env, capture_output=True, text=True, timeout=600)
        if not check(e2e.returncode == 0, "e2e_test.py through nginx passes"):
            print(e2e.stdout[-4000:], e2e.stderr[-8000:])
        served = [g.log_text().count("/v1/") for g in replicas]
        check(min(served) > 0, f"both replicas served /v1/ requests ({served[0]} and {served[1]} log lines)")

        # 2. X-Request-Id through nginx: the client's is kept; nginx makes one when it is absent.
        status, headers, _ = request(listen, "GET", "/v1/hand", headers={"X-Request-Id": "topology-0001"})
        check(status == 200 and headers.get("x-request-id") == "topology-0001",
              f"X-Request-Id of the client echoed through nginx (got {status} {headers.get('x-request-id')})")
        status, headers, _ = request(listen, "GET", "/v1/hand")
        rid = headers.get("x-request-id", "")
        check(status == 200 and re.fullmatch(r"[0-9a-f]{32}", rid) is not None,
              f"without one, nginx's $request_id reaches graspd and comes back (got {rid!r})")
        # graspd writes its access line after the answer: wait (briefly) for it to land.
        deadline = time.monotonic() + 5
        while not any(rid and rid in g.log_text() for g in replicas) and time.monotonic() < deadline:
            time.sleep(0.05)
        check(any(rid and rid in g.log_text() for g in replicas), "that id is in a replica's access log")

        # 3. One replica killed: every request through nginx still succeeds.
        body = Path(args.examples, "shapes", "triangle.json").read_bytes()
        replicas[0].stop(signal.SIGKILL)
        results = []
        for k in range(10):
            results.append(request(listen, "GET", "/readyz")[0])
            results.append(request(listen, "GET", "/v1/hand")[0])
            results.append(request(listen, "POST", "/v1/grasps", body=body,
                                   headers={"Content-Type": "application/json"})[0])
        check(results == [200] * len(results), f"with replica A killed, {len(results)} requests through nginx: "
              f"statuses {sorted(set(results))}")
        r = json.loads(request(listen, "POST", "/v1/grasps", body=body,
                               headers={"Content-Type": "application/json"})[2])
        check(r.get("best", {}).get("q", 0) > 0, "a plan through nginx after the kill has a grasp")
    except Exception as e:  # noqa: BLE001 -- report, then clean up
        check(False, f"topology run: {type(e).__name__}: {e}")
    finally:
        if nginx is not None and nginx.poll() is None:
            nginx.send_signal(signal.SIGQUIT)  # graceful stop
            try:
                nginx.wait(timeout=15)
            except subprocess.TimeoutExpired:
                nginx.kill()
                nginx.wait()
        codes = [g.stop() for g in replicas]
        if len(codes) == 2:
            check(codes[1] == 0, f"replica B exits 0 after SIGTERM (got {codes[1]})")
        if FAILURES:
            for g in replicas:
                print(f"--- {g.log_path.name} (tail)\n{g.log_text()[-3000:]}")
            for name in ("error.log", "nginx.stderr"):
                f = Path(tmp, name)
                if f.exists():
                    print(f"--- {name}\n{f.read_text(errors='replace')[-3000:]}")
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"{len(FAILURES)} failed" if FAILURES else "all topology checks passed")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
