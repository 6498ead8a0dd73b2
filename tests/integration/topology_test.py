#!/usr/bin/env python3
"""The compose topology without a Docker engine: redis, two graspd behind nginx, all on loopback.

Starts redis-server on a free loopback port (no persistence, PING awaited), two graspd with
--redis (--port 0, the port read from "graspd listening on 127.0.0.1:PORT", /readyz awaited), writes a loopback copy of docker/nginx.conf (upstream = the two ports, listen on a free
port, pid, logs and temp paths in a temporary folder), checks it with `nginx -t`, runs nginx in
the foreground, then:
  - e2e_test.py with GRASPD_URL = nginx passes, and both replicas served part of it;
  - X-Request-Id is passed through nginx both ways (the client's, or nginx's own when absent);
  - a contour planned through replica A is a cache hit on replica B (through Redis);
  - stopping Redis mid-run fails no request (a load thread runs through nginx all along), each
    replica logs the outage once, /readyz stays 200 with redis.up false, and once Redis is back
    results are shared again;
  - with one graspd killed (SIGKILL), GETs and POSTs through nginx still succeed;
  - that graspd restarted (same port) is warm: a contour planned before the kill is a hit;
everything it started is stopped at the end, also when a check fails.
Exit 77 (ctest: skipped) only when /usr/sbin/nginx or /usr/bin/redis-server is missing
(scripts/install-deps installs both).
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
import threading
import time
from pathlib import Path

from graspd_proc import read_listen_port, wait_ready_line

NGINX = "/usr/sbin/nginx"
REDIS = "/usr/bin/redis-server"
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


def redis_command(port, *args, timeout=2):
    """One RESP command to Redis on loopback; the reply as str/int/None, or an Exception."""
    with socket.create_connection(("127.0.0.1", port), timeout=timeout) as s:
        s.sendall(b"".join([f"*{len(args)}\r\n".encode()] +
                           [f"${len(a.encode())}\r\n{a}\r\n".encode() for a in args]))
        f = s.makefile("rb")
        line = f.readline()
        kind, rest = line[:1], line[1:].rstrip(b"\r\n")
        if kind == b"+":
            return rest.decode()
        if kind == b":":
            return int(rest)
        if kind == b"$":
            n = int(rest)
            return None if n < 0 else f.read(n + 2)[:-2].decode()
        return RuntimeError(rest.decode(errors="replace"))


class Redis:
    """redis-server in the foreground on 127.0.0.1:port, no persistence."""

    def __init__(self, tmp, port):
        self.port, self.tmp, self.proc = port, tmp, None
        self.start()

    def start(self):
        self.proc = subprocess.Popen([REDIS, "--port", str(self.port), "--bind", "127.0.0.1", "--save", "",
                                      "--appendonly", "no", "--dir", self.tmp],
                                     stdout=open(Path(self.tmp, "redis.log"), "ab"), stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline:
            try:
                if redis_command(self.port, "PING") == "PONG":
                    return
            except OSError:
                pass
            if self.proc.poll() is not None:
                break
            time.sleep(0.02)  # polling interval of a readiness wait
        raise RuntimeError("redis-server did not answer PING:\n" + Path(self.tmp, "redis.log").read_text())

    def stop(self):
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()

    @property
    def url(self):
        return f"redis://127.0.0.1:{self.port}/0"


class Graspd:
    def __init__(self, binary, tmp, name, redis_url=None, port=0):
        self.log_path = Path(tmp, f"graspd-{name}.log")
        self.log = open(self.log_path, "wb")
        env = {k: v for k, v in os.environ.items() if not k.startswith("GRASPD_")}
        cmd = [binary, "--host", "127.0.0.1", "--port", str(port), "--workers", "1"]
        if redis_url:
            cmd += ["--redis", redis_url]
        self.proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=self.log, env=env)
        self.port = self._read_port(20)

    def _read_port(self, timeout):
        port, line = read_listen_port(self.proc, timeout)
        if port is None:
            raise RuntimeError(f"no listening line from graspd, got {line!r}; log:\n{self.log_text()}")
        return port

    def wait_ready(self, timeout=30):
        """Waits for the process's `graspd ready` line: the warm-up plan has run."""
        try:
            wait_ready_line(self.proc, timeout)
        except AssertionError as e:
            raise RuntimeError(f"graspd on {self.port}: {e}:\n{self.log_text()}") from None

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


def plan_body(width, step=30):
    """A rectangle no other check plans (its width picks the contour), a coarse search: fast."""
    return json.dumps({"object": {"polygon": [[0, 0], [width, 0], [width, 40], [0, 40]]},
                       "search": {"step_deg": step}}).encode()


def post_plan(port, body):
    status, _, data = request(port, "POST", "/v1/grasps", body=body, headers={"Content-Type": "application/json"})
    return status, (json.loads(data) if status == 200 else {})


def wait_until(pred, timeout, what):
    """Polls pred (bounded) until it holds; returns whether it did."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            if pred():
                return True
        except OSError:
            pass
        time.sleep(0.05)  # polling interval
    ok = pred()
    if not ok:
        print(f"     (waited {timeout} s for: {what})")
    return ok


def redis_state(port):
    status, _, data = request(port, "GET", "/readyz", timeout=5)
    return status, json.loads(data).get("redis", {}) if status == 200 else {}


def shared_to(port, contour_hash):
    """Whether the replica on port has the result (GET /v1/grasps/{hash}: its cache, else Redis)."""
    return request(port, "GET", "/v1/grasps/" + contour_hash, timeout=5)[0] == 200


class Load(threading.Thread):
    """Requests through nginx until stopped: new contours, repeated ones, /readyz; every status."""

    def __init__(self, port):
        super().__init__(daemon=True)
        self.port, self.statuses, self.halt = port, [], threading.Event()

    def run(self):
        k = 0
        while not self.halt.is_set():
            k += 1
            for method, path, body in (("POST", "/v1/grasps", plan_body(80 + 0.25 * k)),
                                       ("POST", "/v1/grasps", plan_body(80)),
                                       ("GET", "/readyz", None)):
                try:
                    hdrs = {"Content-Type": "application/json"} if body else {}
                    self.statuses.append(request(self.port, method, path, body=body, headers=hdrs)[0])
                except OSError as e:
                    self.statuses.append(f"{type(e).__name__}")

    def stop(self):
        self.halt.set()
        self.join(timeout=120)
        return self.statuses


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
    for tool, package in ((NGINX, "nginx"), (REDIS, "redis-server")):
        if not os.access(tool, os.X_OK):
            print(f"SKIP: {tool} is missing (scripts/install-deps installs Debian's {package})")
            return 77

    tmp = tempfile.mkdtemp(prefix="graspd-topology-")
    os.chmod(tmp, 0o755)  # nginx workers (nobody when started as root) write temp files here
    replicas, nginx, redis, load = [], None, None, None
    try:
        redis = Redis(tmp, free_port())
        replicas = [Graspd(args.graspd, tmp, "a", redis.url), Graspd(args.graspd, tmp, "b", redis.url)]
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
        print(f"graspd on {replicas[0].port} and {replicas[1].port}, nginx on {listen}, redis on {redis.port}",
              flush=True)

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

        a, b = replicas

        # 3. Shared cache: planned on replica A, a hit on replica B (which never planned it).
        status, planned = post_plan(a.port, plan_body(61))
        check(status == 200 and planned.get("cache") == "miss", f"replica A plans a new contour (got {status} "
              f"{planned.get('cache')})")
        h = planned.get("contour_hash", "")
        wait_until(lambda: shared_to(b.port, h), 10, "the result to reach Redis")
        status, on_b = post_plan(b.port, plan_body(61))
        check(status == 200 and on_b.get("cache") == "hit", f"the same contour on replica B is a cache hit "
              f"(got {status} {on_b.get('cache')})")
        check(redis_command(redis.port, "EXISTS", "graspd:v1:" + h) == 1, "Redis holds it under graspd:v1:<hash>")
        ttl = redis_command(redis.port, "TTL", "graspd:v1:" + h)
        check(isinstance(ttl, int) and 0 < ttl <= 86400, f"with a TTL of at most a day (got {ttl})")

        # 4. Redis stopped mid-run: no request fails; /readyz stays 200 and says so; one log line
        # each; results are shared again once it is back.
        logged = [(g.log_text().count("redis_down"), g.log_text().count("redis_up")) for g in replicas]
        load = Load(listen)
        load.start()
        wait_until(lambda: len(load.statuses) >= 6, 30, "the load thread to run")
        redis.stop()
        for g, name in ((a, "A"), (b, "B")):
            check(wait_until(lambda: redis_state(g.port) == (200, {"enabled": True, "up": False, "url": redis.url}),
                             10, f"{name} to notice"), f"with Redis stopped, replica {name}'s /readyz is 200 "
                  "with redis.up false")
        n = len(load.statuses)
        wait_until(lambda: len(load.statuses) >= n + 30, 60, "30 requests without Redis")
        status, _, metrics = request(a.port, "GET", "/metrics")
        check(b"graspd_redis_up 0" in metrics, "/metrics says graspd_redis_up 0")
        redis.start()  # same port, empty
        for g, name in ((a, "A"), (b, "B")):
            check(wait_until(lambda: redis_state(g.port)[1].get("up") is True, 30, f"{name} to reconnect"),
                  f"replica {name} reconnects once Redis is back")
        n = len(load.statuses)
        wait_until(lambda: len(load.statuses) >= n + 6, 30, "requests with Redis back")
        statuses = load.stop()
        load = None
        check(len(statuses) > 36 and all(st == 200 for st in statuses),
              f"{len(statuses)} requests through nginx across the outage, statuses {sorted(set(map(str, statuses)))}")
        for g, name, (down0, up0) in zip((a, b), ("A", "B"), logged):
            down, up = g.log_text().count("redis_down") - down0, g.log_text().count("redis_up") - up0
            check(down == 1 and up == 1, f"replica {name} logged the outage once and the recovery once "
                  f"(redis_down {down}, redis_up {up} lines)")
        status, planned = post_plan(a.port, plan_body(62))
        h = planned.get("contour_hash", "")
        check(wait_until(lambda: shared_to(b.port, h), 10, "the result to reach Redis")
              and post_plan(b.port, plan_body(62))[1].get("cache") == "hit",
              "after the outage, a contour planned on A is a hit on B again")
        check(b"graspd_redis_hits_total" in request(b.port, "GET", "/metrics")[2], "/metrics counts Redis hits")

        # 5. One replica killed: every request through nginx still succeeds.
        status, before = post_plan(a.port, plan_body(63))
        h = before.get("contour_hash", "")
        check(wait_until(lambda: redis_command(redis.port, "EXISTS", "graspd:v1:" + h) == 1, 10, "the write"),
              "a contour planned on A is in Redis before A is killed")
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

        # 6. The killed replica restarted (same port): warm through Redis.
        restarted = Graspd(args.graspd, tmp, "a2", redis.url, port=a.port)
        replicas.append(restarted)
        restarted.wait_ready()
        status, again = post_plan(restarted.port, plan_body(63))
        check(status == 200 and again.get("cache") == "hit",
              f"replica A restarted after SIGKILL: the contour it planned before is a hit (got {again.get('cache')})")
        for k in ("cache", "request_id", "timing_ms"):
            again.pop(k, None)
            before.pop(k, None)
        check(again == before, "and the same answer as before the kill")
    except Exception as e:  # noqa: BLE001 -- report, then clean up
        check(False, f"topology run: {type(e).__name__}: {e}")
    finally:
        if load is not None:
            load.stop()
        if nginx is not None and nginx.poll() is None:
            nginx.send_signal(signal.SIGQUIT)  # graceful stop
            try:
                nginx.wait(timeout=15)
            except subprocess.TimeoutExpired:
                nginx.kill()
                nginx.wait()
        codes = [g.stop() for g in replicas]
        if len(codes) >= 2:
            check(codes[1] == 0, f"replica B exits 0 after SIGTERM (got {codes[1]})")
        if redis is not None:
            redis.stop()
        if FAILURES:
            for g in replicas:
                print(f"--- {g.log_path.name} (tail)\n{g.log_text()[-3000:]}")
            for name in ("error.log", "nginx.stderr", "redis.log"):
                f = Path(tmp, name)
                if f.exists():
                    print(f"--- {name}\n{f.read_text(errors='replace')[-3000:]}")
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"{len(FAILURES)} failed" if FAILURES else "all topology checks passed")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
