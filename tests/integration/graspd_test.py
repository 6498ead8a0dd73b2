#!/usr/bin/env python3
"""Integration tests of graspd: the real binary on an ephemeral loopback port, spoken to over HTTP.

Each group (--group) starts the graspd it needs with --port 0, reads the port from its stdout,
waits for /readyz, runs, and ends it with SIGTERM, expecting exit status 0. Every response the
suite receives is validated against the OpenAPI document the server serves (jsonschema, draft
2020-12, $refs resolved within the document), and none may carry an EXCEPTION_WHAT header.

Only the Python standard library and python3-jsonschema (Debian) are used.
"""

import argparse
import base64
import http.client
import importlib.metadata
import gzip
import json
import math
import os
import re
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import unittest
import urllib.parse
import struct
import xml.etree.ElementTree as ET
import zlib
from concurrent.futures import ThreadPoolExecutor

import jsonschema

from graspd_proc import read_listen_port

ARGS = None
OPENAPI = None  # the OpenApi of the first server started (all serve the same embedded document)

# ----------------------------------------------------------------------------- shapes

def disc(diameter, n=64, cx=0.0, cy=0.0):
    r = diameter / 2
    return [[cx + r * math.cos(2 * math.pi * k / n), cy + r * math.sin(2 * math.pi * k / n)] for k in range(n)]


def rectangle(w, h, x=0.0, y=0.0):
    return [[x, y], [x + w, y], [x + w, y + h], [x, y + h]]


def plan_request(polygon, step=10.0, **extra):
    r = {"object": {"polygon": polygon}, "search": {"from_deg": 0, "to_deg": 359, "step_deg": step}}
    r.update(extra)
    return r


def long_request(step=0.125, deadline_ms=60000):
    """A sweep of seconds on one worker: a 150 mm disc at a fine step."""
    return plan_request(disc(150, n=128), step=step, deadline_ms=deadline_ms)


# ----------------------------------------------------------------------------- OpenAPI checks

def pointer_escape(s):
    return s.replace("~", "~0").replace("/", "~1")


class OpenApi:
    """Finds the response object of (method, path, status) and validates an answer against it."""

    BASE = "urn:graspd:openapi"

    def __init__(self, doc):
        self.doc = doc
        version = tuple(int(x) for x in importlib.metadata.version("jsonschema").split(".")[:2])
        if version >= (4, 18):
            from referencing import Registry, Resource
            from referencing.jsonschema import DRAFT202012
            registry = Registry().with_resource(self.BASE, Resource(contents=doc, specification=DRAFT202012))
            self._validator = lambda ref: jsonschema.Draft202012Validator({"$ref": ref}, registry=registry)
        else:
            resolver_for = lambda: jsonschema.RefResolver(base_uri=self.BASE, referrer=doc, store={self.BASE: doc})
            self._validator = lambda ref: jsonschema.Draft202012Validator({"$ref": ref}, resolver=resolver_for())
        exact = [p for p in doc["paths"] if "{" not in p]
        templated = [p for p in doc["paths"] if "{" in p]
        def pattern(template):
            parts = re.split(r"(\{[^/]+\})", template)
            return re.compile("^" + "".join("[^/]+" if x.startswith("{") else re.escape(x) for x in parts) + "$")
        self.routes = [(pattern(p), p) for p in exact + templated]
        self.checked = 0

    def get(self, pointer):
        node = self.doc
        for part in pointer.lstrip("/").split("/"):
            node = node[part.replace("~1", "/").replace("~0", "~")]
        return node

    def resolve(self, pointer):
        node = self.get(pointer)
        while "$ref" in node:
            pointer = node["$ref"][1:]
            node = self.get(pointer)
        return pointer, node

    def template(self, path):
        for rx, p in self.routes:
            if rx.match(path):
                return p
        return None

    def response_pointer(self, method, path, status):
        template = self.template(urllib.parse.urlsplit(path).path)
        if template is None:
            assert status in (400, 404), f"{method} {path}: undocumented path answered {status}"
            return "/components/responses/" + ("NotFound" if status == 404 else "BadRequest")
        op_method = "get" if method == "HEAD" else method.lower()
        op = self.doc["paths"][template].get(op_method)
        if op is None:
            assert status in (400, 405), f"{method} {template}: undocumented method answered {status}"
            # 405 is no operation's answer (info.description says every path gives it for the
            # methods it lacks): its body is the same problem JSON as a 400's, its Allow header is
            # required below.
            return "/components/responses/BadRequest"
        base = "/paths/" + pointer_escape(template) + "/" + op_method + "/responses/"
        if str(status) in op["responses"]:
            return base + str(status)
        # Broken HTTP framing (400) and a connection past --client-connections (429) can meet any
        # operation; 500 is every operation's default.
        assert status in (400, 429, 500), f"{method} {template}: status {status} is not documented"
        if status == 429:  # too-many-connections: the same problem body as too-many-requests
            return "/components/responses/TooManyRequests"
        return base + "default" if status == 500 else "/components/responses/BadRequest"

    def validate_value(self, pointer, value, what):
        ref = self.BASE + "#" + urllib.parse.quote(pointer, safe="/~")
        errors = sorted(self._validator(ref).iter_errors(value), key=lambda e: list(e.path))
        if errors:
            e = errors[0]
            raise AssertionError(f"{what}: {e.message} at {list(e.absolute_path)} (schema {pointer})")

    def check(self, method, path, resp):
        what = f"{method} {path} -> {resp.status}"
        assert "exception_what" not in resp.headers, f"{what}: EXCEPTION_WHAT header leaked"
        rid = resp.header("x-request-id")
        assert rid and re.fullmatch(r"[A-Za-z0-9._-]{1,64}", rid), f"{what}: X-Request-Id {rid!r}"
        pointer, spec = self.resolve(self.response_pointer(method, path, resp.status))
        for name, h in spec.get("headers", {}).items():
            hp, _ = self.resolve(pointer + "/headers/" + pointer_escape(name))
            value = resp.header(name.lower())
            if value is not None:
                self.validate_value(hp + "/schema", value, f"{what}: header {name}")
        required_headers = {401: "www-authenticate", 405: "allow", 429: "retry-after", 503: "retry-after"}
        if resp.status in required_headers:
            assert resp.header(required_headers[resp.status]), f"{what}: no {required_headers[resp.status]}"
        content = spec.get("content")
        if not content or method == "HEAD":
            if not content:
                assert resp.body == b"", f"{what}: a body where none is documented"
            self.checked += 1
            return
        ctype = resp.header("content-type") or ""
        media = ctype.split(";")[0].strip()
        key = ctype if ctype in content else media if media in content else None
        assert key is not None, f"{what}: Content-Type {ctype!r} is not among {list(content)}"
        if media in ("application/json", "application/problem+json"):
            data = json.loads(resp.body)
            self.validate_value(pointer + "/content/" + pointer_escape(key) + "/schema", data, what)
            if media == "application/problem+json":
                assert data["status"] == resp.status, f"{what}: problem status {data['status']}"
                assert data["request_id"] == rid, f"{what}: problem request_id"
                assert data["detail"], f"{what}: empty detail"
        elif not media.startswith("image/") or media.endswith("+xml"):
            resp.body.decode("utf-8")
        self.checked += 1


# ----------------------------------------------------------------------------- HTTP

class Response:
    def __init__(self, status, headers, body, elapsed):
        self.status = status
        self.headers = {}
        for k, v in headers:
            self.headers.setdefault(k.lower(), []).append(v)
        self.body = body
        self.elapsed = elapsed

    def header(self, name):
        v = self.headers.get(name.lower())
        return v[0] if v else None

    def json(self):
        return json.loads(self.body)

    def __repr__(self):
        return f"<{self.status} {self.body[:300]!r}>"


def parse_raw_response(data):
    head, _, body = data.partition(b"\r\n\r\n")
    lines = head.decode("latin-1").split("\r\n")
    status = int(lines[0].split(" ")[1])
    headers = [tuple(x.strip() for x in line.split(":", 1)) for line in lines[1:] if ":" in line]
    length = next((int(v) for k, v in headers if k.lower() == "content-length"), None)
    if length is not None:
        body = body[:length]
    return status, headers, body


class Graspd:
    """A graspd process on 127.0.0.1 and a free port."""

    def __init__(self, *flags, binary=None, env=None, ready=True):
        self.log = tempfile.NamedTemporaryFile(prefix="graspd-", suffix=".log", delete=False)
        full_env = {k: v for k, v in os.environ.items() if not k.startswith("GRASPD_")}
        full_env.update(env or {})
        self.proc = subprocess.Popen([binary or ARGS.graspd, "--host", "127.0.0.1", "--port", "0", *flags],
                                     stdout=subprocess.PIPE, stderr=self.log, env=full_env)
        self.port = self._read_port(timeout=20)
        self.token = None
        global OPENAPI
        if ready:
            self.wait_ready()
        if OPENAPI is None:
            served = self.request("GET", "/openapi.json", check=False)
            assert served.status == 200, served
            OPENAPI = OpenApi(served.json())
            with open(ARGS.openapi, encoding="utf-8") as f:
                assert served.json() == json.load(f), "served /openapi.json differs from server/openapi.json"
            OPENAPI.check("GET", "/openapi.json", served)

    def _read_port(self, timeout):
        port, line = read_listen_port(self.proc, timeout)
        if port is None:
            self.proc.kill()
            raise AssertionError(f"no listening line from graspd, got {line!r}; log:\n{self.log_text()}")
        return port

    def log_text(self):
        with open(self.log.name, encoding="utf-8", errors="replace") as f:
            return f.read()[-4000:]

    def wait_ready(self, timeout=30):
        deadline = time.monotonic() + timeout
        last = None
        while time.monotonic() < deadline:
            try:
                last = self.request("GET", "/readyz")
                if last.status == 200:
                    return
            except OSError as e:
                last = e
            time.sleep(0.02)  # polling interval of a readiness wait, not a stand-in for one
        raise AssertionError(f"graspd not ready in {timeout} s: {last}")

    def request(self, method, path, body=None, headers=None, timeout=60, check=True, auth=True):
        headers = dict(headers or {})
        if isinstance(body, (dict, list)):
            body = json.dumps(body).encode()
            headers.setdefault("Content-Type", "application/json")
        if auth and self.token and "Authorization" not in headers:
            headers["Authorization"] = "Bearer " + self.token
        conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=timeout)
        try:
            t0 = time.monotonic()
            conn.request(method, path, body=body, headers=headers)
            r = conn.getresponse()
            data = r.read()
            resp = Response(r.status, r.getheaders(), data, time.monotonic() - t0)
        finally:
            conn.close()
        if check and OPENAPI is not None:
            OPENAPI.check(method, path, resp)
        return resp

    def raw(self, data, method, path, timeout=10):
        """Sends bytes as they are; returns (Response, seconds until the answer, closed by server)."""
        s = socket.create_connection(("127.0.0.1", self.port), timeout=timeout)
        try:
            t0 = time.monotonic()
            s.sendall(data)
            got = b""
            closed = False
            answered = None
            while True:
                try:
                    chunk = s.recv(65536)
                except socket.timeout:
                    break
                except ConnectionResetError:
                    closed = True
                    break
                if answered is None and chunk:
                    answered = time.monotonic() - t0
                if not chunk:
                    closed = True
                    break
                got += chunk
                head, sep, rest = got.partition(b"\r\n\r\n")
                if sep:
                    m = re.search(rb"(?i)content-length:\s*(\d+)", head)
                    if m and len(rest) >= int(m.group(1)) and not re.search(rb"(?i)connection:\s*close", head):
                        break  # complete, and the server keeps the connection
            status, headers, body = parse_raw_response(got)
            resp = Response(status, headers, body, answered)
            OPENAPI.check(method, path, resp)
            return resp, answered, closed
        finally:
            s.close()

    def metrics(self):
        text = self.request("GET", "/metrics").body.decode()
        out = {}
        for line in text.splitlines():
            if line and not line.startswith("#"):
                name, value = line.rsplit(" ", 1)
                out[name] = float(value)
        return out

    def stop(self, sig=signal.SIGTERM, timeout=60):
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
        try:
            return self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            raise AssertionError(f"graspd did not exit {timeout} s after {sig}; log:\n{self.log_text()}")

    def close(self, test):
        code = self.stop()
        test.assertEqual(code, 0, f"graspd exit status; log:\n{self.log_text()}")
        out = self.log_text()
        test.assertNotIn("EXCEPTION_WHAT", out)
        os.unlink(self.log.name)


def metric(m, name, **labels):
    key = name + ("{" + ",".join(f'{k}="{v}"' for k, v in labels.items()) + "}" if labels else "")
    return m.get(key, 0.0)


def wait_until(predicate, timeout, what):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.01)  # polling interval
    raise AssertionError(f"timed out waiting for {what}")


def sweeps_admitted(g):
    m = g.metrics()
    return metric(m, "graspd_sweeps_in_flight") + metric(m, "graspd_sweeps_queued")


def problem_slug(resp):
    return resp.json()["type"].rsplit("/", 1)[1]


class ServerCase(unittest.TestCase):
    """One graspd for the whole class."""

    FLAGS = ()
    BINARY = None
    ENV = None

    @classmethod
    def setUpClass(cls):
        cls.g = Graspd(*cls.FLAGS, binary=cls.BINARY and getattr(ARGS, cls.BINARY), env=cls.ENV)

    @classmethod
    def tearDownClass(cls):
        code = cls.g.stop()
        if code != 0:
            raise AssertionError(f"graspd exit status {code}; log:\n{cls.g.log_text()}")


# ============================================================================= group: api

class Endpoints(ServerCase):
    FLAGS = ("--workers", "2", "--max-body-bytes", "64K", "--max-poses", "5", "--max-deadline-ms", "30000")

    def test_root_lists_the_endpoints(self):
        r = self.g.request("GET", "/")
        self.assertEqual(r.status, 200)
        for path in ("/v1/grasps", "/v1/grasps/evaluate", "/v1/quality", "/v1/hand", "/openapi.json", "/metrics", "/readyz"):
            self.assertIn(path, r.body.decode())

    def test_health(self):
        self.assertEqual(self.g.request("GET", "/livez").json(), {"status": "alive"})
        r = self.g.request("GET", "/readyz")
        self.assertEqual(r.status, 200)
        self.assertEqual(r.json()["workers"], 2)
        self.assertEqual(r.json()["sweeps"]["capacity"], 4)
        self.assertEqual(self.g.request("HEAD", "/livez").status, 200)

    def test_metrics_are_prometheus_text(self):
        self.g.request("GET", "/v1/hand")
        r = self.g.request("GET", "/metrics")
        self.assertEqual(r.header("content-type"), "text/plain; version=0.0.4; charset=utf-8")
        text = r.body.decode()
        for name in ("graspd_http_requests_total", "graspd_http_request_duration_seconds_bucket",
                     "graspd_sweep_duration_seconds", "graspd_cache_hits_total", "graspd_cache_misses_total",
                     "graspd_cache_evictions_total", "graspd_cache_bytes", "graspd_cache_entries",
                     "graspd_sweeps_queued", "graspd_sweeps_in_flight", "graspd_build_info"):
            self.assertIn(name, text)
        for line in text.splitlines():
            if line.startswith("#"):
                self.assertRegex(line, r"^# (HELP|TYPE) graspd_[a-z_]+ ")
            else:
                self.assertRegex(line, r'^graspd_[a-z_]+(\{[a-z_]+="[^"]*"(,[a-z_]+="[^"]*")*\})? [-+0-9.eInf]+$')
        self.assertIn('graspd_http_requests_total{route="/v1/hand",method="GET",status="200"}', text)
        self.assertRegex(text, r'graspd_build_info\{version="[0-9.]+",algorithm_version="[^"]+",httplib="0\.11\.4"\} 1')

    def test_hand_lists_every_default(self):
        d = self.g.request("GET", "/v1/hand").json()
        self.assertEqual(d["hand"]["link_length_mm"]["palm"], 80.0)
        self.assertEqual(d["limits"]["max_poses"], 5)  # --max-poses reaches the api's limits
        self.assertIn("s_ind", d["quality"])

    def test_plan_answers_the_result_with_cache_and_request_id(self):
        r = self.g.request("POST", "/v1/grasps", plan_request(rectangle(70, 50), step=15),
                           headers={"X-Request-Id": "robot-cell.7_a"})
        self.assertEqual(r.status, 200, r)
        body = r.json()
        self.assertEqual(body["cache"], "miss")
        self.assertEqual(body["request_id"], "robot-cell.7_a")
        self.assertEqual(r.header("x-request-id"), "robot-cell.7_a")
        self.assertEqual(len(body["curve"]), 24)
        self.assertAlmostEqual(body["object"]["centroid"][0], 35.0, places=9)
        self.assertTrue(body["best"]["feasible"])
        etag = r.header("etag")
        self.assertRegex(etag, r'^"[0-9a-f]{32}"$')
        again = self.g.request("POST", "/v1/grasps", plan_request(rectangle(70, 50), step=15),
                               headers={"If-None-Match": etag})
        self.assertEqual(again.status, 304)
        self.assertEqual(again.header("etag"), etag)
        other = self.g.request("POST", "/v1/grasps", plan_request(rectangle(70, 50), step=15),
                               headers={"If-None-Match": '"0000"', "X-Request-Id": "bad id with spaces"})
        self.assertEqual(other.status, 200)
        self.assertEqual(other.json()["cache"], "hit")
        self.assertNotEqual(other.header("x-request-id"), "bad id with spaces")

    def test_plan_answers_gzip_when_accepted_and_nothing_else_is_compressed(self):
        body = plan_request(rectangle(64, 40), step=30)

        def strip(d):
            return {k: v for k, v in d.items() if k not in ("timing_ms", "request_id", "cache")}

        # The first request (a miss, answered while the result is computed) asks for gzip.
        first = self.g.request("POST", "/v1/grasps", body, headers={"Accept-Encoding": "gzip"}, check=False)
        self.assertEqual(first.status, 200, first)
        self.assertEqual(first.header("content-encoding"), "gzip")
        self.assertEqual(json.loads(gzip.decompress(first.body))["cache"], "miss")
        plain = self.g.request("POST", "/v1/grasps", body)
        self.assertEqual(plain.status, 200, plain)
        self.assertIsNone(plain.header("content-encoding"))
        self.assertEqual(plain.header("vary"), "Accept-Encoding")
        self.assertEqual(strip(json.loads(gzip.decompress(first.body))), strip(plain.json()))
        for ae in ("gzip", "deflate, gzip, br", "*", "GZIP;q=0.5"):
            z = self.g.request("POST", "/v1/grasps", body, headers={"Accept-Encoding": ae}, check=False)
            self.assertEqual(z.status, 200, ae)
            self.assertEqual(z.header("content-encoding"), "gzip", ae)
            self.assertEqual(z.header("content-type"), "application/json", ae)
            self.assertEqual(z.header("vary"), "Accept-Encoding", ae)
            # JSON compresses well (about 3x; refined poses carry fewer repeated digits)
            self.assertLess(len(z.body), len(plain.body) / 2.5, ae)
            decoded = json.loads(gzip.decompress(z.body))  # one valid member: CRC and length checked
            self.assertEqual(decoded["cache"], "hit", ae)
            self.assertEqual(decoded["request_id"], z.header("x-request-id"), ae)
            self.assertEqual(strip(decoded), strip(plain.json()), ae)
            self.assertTrue(z.header("etag").endswith('-gzip"'), z.header("etag"))
            self.assertNotEqual(z.header("etag"), plain.header("etag"))
            same = self.g.request("POST", "/v1/grasps", body,
                                  headers={"Accept-Encoding": ae, "If-None-Match": z.header("etag")}, check=False)
            self.assertEqual(same.status, 304, ae)
        for ae in ("br", "gzip;q=0", "identity", "*, gzip;q=0"):
            r = self.g.request("POST", "/v1/grasps", body, headers={"Accept-Encoding": ae})
            self.assertEqual(r.status, 200, ae)
            self.assertIsNone(r.header("content-encoding"), ae)
            self.assertEqual(strip(r.json()), strip(plain.json()), ae)
        # Other answers go out as they are, whatever the client accepts (no per-response brotli).
        got = self.g.request("GET", "/v1/grasps/" + plain.json()["contour_hash"], headers={"Accept-Encoding": "br, gzip"})
        self.assertEqual(got.status, 200, got)
        self.assertIsNone(got.header("content-encoding"))
        self.assertEqual(got.json()["contour_hash"], plain.json()["contour_hash"])

    def test_cached_result_by_hash_in_the_canonical_frame(self):
        r = self.g.request("POST", "/v1/grasps", plan_request(disc(60, cx=100, cy=-20), step=30))
        self.assertEqual(r.status, 200, r)
        h = r.json()["contour_hash"]
        got = self.g.request("GET", "/v1/grasps/" + h)
        self.assertEqual(got.status, 200, got)
        self.assertEqual(got.json()["contour_hash"], h)
        self.assertEqual(got.json()["cache"], "hit")
        self.assertAlmostEqual(got.json()["object"]["centroid"][0], 0.0, places=5)  # canonical frame
        posted = r.json()["best"]["palm"]
        canonical = got.json()["best"]["palm"]
        self.assertAlmostEqual(posted["x"] - canonical["x"], r.json()["object"]["centroid"][0], places=9)
        self.assertEqual(self.g.request("GET", "/v1/grasps/" + h, headers={"If-None-Match": got.header("etag")}).status, 304)
        self.assertEqual(self.g.request("HEAD", "/v1/grasps/" + h).status, 200)
        missing = self.g.request("GET", "/v1/grasps/sha256:" + "0" * 64)
        self.assertEqual(missing.status, 404)
        self.assertIn("POST /v1/grasps", missing.json()["detail"])
        self.assertEqual(self.g.request("GET", "/v1/grasps/not-a-hash").status, 404)

    def test_evaluate_scores_poses_as_sent(self):
        poses = [{"palm": {"x": 0.1, "y": -30.3 - k, "angle_deg": 90},
                  "joints_deg": {"index": [10, 60, 70], "thumb": [55, 80]}} for k in range(5)]
        r = self.g.request("POST", "/v1/grasps/evaluate", {"object": {"polygon": disc(60)}, "poses": poses})
        self.assertEqual(r.status, 200, r)
        grasps = r.json()["grasps"]
        self.assertEqual(len(grasps), 5)
        for pose, g in zip(poses, grasps):
            self.assertEqual(g["palm"], pose["palm"])
        too_many = self.g.request("POST", "/v1/grasps/evaluate", {"object": {"polygon": disc(60)}, "poses": poses * 2})
        self.assertIn(too_many.status, (400, 422))

    def test_quality_scores_explicit_contacts(self):
        four = {"contacts": [{"point": [1, 0.5], "normal": [-1, 0]}, {"point": [-1, -0.5], "normal": [1, 0]},
                             {"point": [0.5, 1], "normal": [0, -1]}, {"point": [-0.5, -1], "normal": [0, 1]}],
                "mu": 0, "reference": [0, 0], "torque_scale": 1}
        r = self.g.request("POST", "/v1/quality", four)
        self.assertEqual(r.status, 200, r)
        self.assertTrue(r.json()["form_closure"])
        self.assertAlmostEqual(r.json()["epsilon_frictionless"], 0.35355, delta=1e-4)
        self.assertEqual([c["link"] for c in r.json()["contacts"]], [-1] * 4)
        pinch = {"contacts": [{"point": [1, 0], "normal": [-1, 0]}, {"point": [-1, 0], "normal": [1, 0]}],
                 "mu": 0.5, "reference": [0, 0], "torque_scale": 1}
        r = self.g.request("POST", "/v1/quality", pinch)
        self.assertEqual(r.status, 200, r)
        self.assertAlmostEqual(r.json()["epsilon"], 1 / 3, delta=1e-4)
        self.assertFalse(r.json()["form_closure"])
        self.assertEqual(r.json()["epsilon_frictionless"], 0)
        pinch["mu"] = 0
        r = self.g.request("POST", "/v1/quality", pinch)
        self.assertEqual(r.status, 200, r)
        self.assertFalse(r.json()["form_closure"])
        self.assertEqual(r.json()["epsilon_frictionless"], 0)
        self.assertEqual(r.json()["epsilon"], 0)

    def test_quality_rejects_degenerate_contacts(self):
        one = {"contacts": [{"point": [1, 0], "normal": [-1, 0]}]}
        r = self.g.request("POST", "/v1/quality", one)
        self.assertEqual(r.status, 422, r)
        self.assertEqual(r.json()["pointer"], "/contacts")
        zero = {"contacts": [{"point": [1, 0], "normal": [0, 0]}, {"point": [-1, 0], "normal": [1, 0]}]}
        r = self.g.request("POST", "/v1/quality", zero)
        self.assertEqual(r.status, 422, r)
        self.assertEqual(r.json()["pointer"], "/contacts/0/normal")
        typed = {"contacts": [{"point": "here", "normal": [-1, 0]}, {"point": [-1, 0], "normal": [1, 0]}]}
        r = self.g.request("POST", "/v1/quality", typed)
        self.assertEqual(r.status, 400, r)
        self.assertEqual(r.json()["pointer"], "/contacts/0/point")
        r = self.g.request("POST", "/v1/quality", b'{"contacts": [{"point": [NaN, 0], "normal": [1, 0]}]}',
                           headers={"Content-Type": "application/json"})
        self.assertEqual(r.status, 400, r)
        r = self.g.request("POST", "/v1/quality", {"contacts": [], "torque_scale": 0})
        self.assertEqual(r.status, 422, r)

    def test_grasps_carry_closure_metrics(self):
        r = self.g.request("POST", "/v1/grasps", plan_request(rectangle(80, 70), step=15))
        self.assertEqual(r.status, 200, r)
        self.assertTrue(r.json()["best"]["closure"]["form_closure"])

    def test_malformed_json_is_400_with_its_position(self):
        r = self.g.request("POST", "/v1/grasps", b'{"object": {"polygon": [[0,0],', headers={"Content-Type": "application/json"})
        self.assertEqual(r.status, 400)
        self.assertEqual(problem_slug(r), "malformed-json")
        self.assertRegex(r.json()["detail"], r"\d")

    def test_schema_errors_are_400_with_pointers(self):
        r = self.g.request("POST", "/v1/grasps", {"object": {"polygon": rectangle(70, 50)}, "serch": {}})
        self.assertEqual(r.status, 400)
        self.assertEqual(problem_slug(r), "invalid-request")
        self.assertEqual(r.json()["pointer"], "/serch")
        self.assertIn("search", r.json()["detail"])  # did you mean

    def test_unplannable_values_are_422_with_pointers(self):
        r = self.g.request("POST", "/v1/grasps", plan_request(rectangle(70, 50), step=0))
        self.assertEqual(r.status, 422)
        self.assertEqual(r.json()["pointer"], "/search/step_deg")
        r = self.g.request("POST", "/v1/grasps", plan_request([[0, 0], [1, 1], [2, 2]]))
        self.assertEqual(r.status, 422)
        self.assertEqual(problem_slug(r), "degenerate-object")
        r = self.g.request("POST", "/v1/grasps", plan_request(disc(400)))
        self.assertEqual(problem_slug(r), "object-too-large")

    def test_deadline_ms_is_validated(self):
        r = self.g.request("POST", "/v1/grasps", plan_request(rectangle(70, 50), deadline_ms=40000))
        self.assertEqual(r.status, 422)
        self.assertEqual(r.json()["pointer"], "/deadline_ms")
        self.assertIn("30000", r.json()["detail"])
        r = self.g.request("POST", "/v1/grasps", plan_request(rectangle(70, 50), deadline_ms="soon"))
        self.assertEqual(r.status, 400)
        self.assertEqual(r.json()["pointer"], "/deadline_ms")

    def test_a_sweep_past_its_deadline_is_503(self):
        t0 = time.monotonic()
        r = self.g.request("POST", "/v1/grasps", long_request(step=0.05, deadline_ms=200))
        self.assertEqual(r.status, 503, r)
        self.assertEqual(problem_slug(r), "cancelled")
        self.assertIn("deadline_ms", r.json()["detail"])
        self.assertIsNone(r.header("etag"))  # the tag is the result's, and there is none
        self.assertLess(time.monotonic() - t0, 5)

    def test_unknown_path_is_404_and_wrong_method_405(self):
        r = self.g.request("GET", "/v2/grasps")
        self.assertEqual(r.status, 404)
        for method, path, allow in (("GET", "/v1/grasps", "POST"), ("DELETE", "/v1/grasps", "POST"),
                                    ("PUT", "/v1/hand", "GET, HEAD"), ("POST", "/metrics", "GET, HEAD"),
                                    ("GET", "/v1/grasps/evaluate", "POST")):
            r = self.g.request(method, path, body=b"{}" if method in ("PUT", "POST") else None,
                               headers={"Content-Type": "application/json"})
            self.assertEqual(r.status, 405, f"{method} {path}")
            self.assertEqual(r.header("allow"), allow)
            self.assertEqual(problem_slug(r), "method-not-allowed")

    def test_content_type_and_encoding(self):
        r = self.g.request("POST", "/v1/grasps", b"object", headers={"Content-Type": "text/plain"})
        self.assertEqual(r.status, 415)
        self.assertIn("application/json", r.json()["detail"])
        r = self.g.request("POST", "/v1/grasps/evaluate", b"\x89PNG", headers={"Content-Type": "image/png"})
        self.assertEqual(r.status, 415)
        r = self.g.request("POST", "/v1/grasps", b"{}", headers={})
        self.assertEqual(r.status, 415)
        r = self.g.request("POST", "/v1/grasps", b"\x1f\x8b\x08\x00", headers={"Content-Type": "application/json",
                                                                               "Content-Encoding": "gzip"})
        self.assertEqual(r.status, 415)
        self.assertIn("uncompressed", r.json()["detail"])

    def test_image_inputs_are_decoded(self):
        png = read_shape_png("rectangle.png")
        cases = [
            ("json", json.dumps({"object": {"image": base64.b64encode(png).decode(), "pixels_per_mm": 4},
                                 "search": {"step_deg": 30}}).encode(),
             {"Content-Type": "application/json"}),
            ("raw", png, {"Content-Type": "image/png"}),
            ("multipart", *multipart_body(png, {"pixels_per_mm": 4, "search": {"step_deg": 30}})),
        ]
        for name, body, headers in cases:
            r = self.g.request("POST", "/v1/grasps?pixels_per_mm=4&step_deg=30" if name == "raw" else "/v1/grasps",
                               body, headers)
            self.assertEqual(r.status, 200, (name, r))
            self.assertIn("palm_px", r.json()["best"], name)
            self.assertEqual(r.json()["image"]["format"], "png", name)

    def test_oversized_body_is_413_before_it_is_read(self):
        # Headers promising 1 GB and no body at all: the answer must come at once (the server's
        # read timeout is 5 s), and the connection must then be closed.
        req = (b"POST /v1/grasps HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\n"
               b"Content-Length: 1000000000\r\n\r\n")
        r, answered, closed = self.g.raw(req, "POST", "/v1/grasps")
        self.assertEqual(r.status, 413)
        self.assertLess(answered, 1.0)
        self.assertTrue(closed)
        self.assertIn("65536", r.json()["detail"])
        # The same to Expect: 100-continue: 413 instead of 100.
        req = (b"POST /v1/grasps HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\nExpect: 100-continue\r\n"
               b"Content-Length: 1000000\r\n\r\n")
        r, answered, closed = self.g.raw(req, "POST", "/v1/grasps")
        self.assertEqual(r.status, 413)
        self.assertLess(answered, 1.0)

    def test_expect_continue_within_the_limit_plans(self):
        body = json.dumps(plan_request(rectangle(70, 50), step=30)).encode()
        s = socket.create_connection(("127.0.0.1", self.g.port), timeout=10)
        try:
            s.sendall(b"POST /v1/grasps HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\n"
                      b"Expect: 100-continue\r\nConnection: close\r\nContent-Length: %d\r\n\r\n" % len(body))
            self.assertTrue(s.recv(64).startswith(b"HTTP/1.1 100"))
            s.sendall(body)
            data = b""
            while chunk := s.recv(65536):
                data += chunk
        finally:
            s.close()
        status, headers, payload = parse_raw_response(data)
        OPENAPI.check("POST", "/v1/grasps", Response(status, headers, payload, 0))
        self.assertEqual(status, 200)

    def test_chunked_and_lengthless_bodies_are_411(self):
        req = (b"POST /v1/grasps HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\n"
               b"Transfer-Encoding: chunked\r\n\r\n2\r\n{}\r\n0\r\n\r\n")
        r, _, closed = self.g.raw(req, "POST", "/v1/grasps")
        self.assertEqual(r.status, 411)
        self.assertIn("Content-Length", r.json()["detail"])
        self.assertTrue(closed)
        req = b"POST /v1/grasps/evaluate HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\n\r\n"
        r, _, closed = self.g.raw(req, "POST", "/v1/grasps/evaluate")
        self.assertEqual(r.status, 411)
        self.assertTrue(closed)

    def test_broken_http_is_400_problem(self):
        r, _, _ = self.g.raw(b"NONSENSE\r\n\r\n", "GET", "/")
        self.assertEqual(r.status, 400)
        self.assertEqual(problem_slug(r), "bad-request")
        req = (b"POST /v1/grasps HTTP/1.1\r\nHost: t\r\nContent-Type: application/json\r\n"
               b"Content-Length: 5\r\nContent-Length: 6\r\n\r\n{}{}{}")
        r, _, _ = self.g.raw(req, "POST", "/v1/grasps")
        self.assertEqual(r.status, 400)

    def test_keep_alive_survives_an_error_without_a_body(self):
        conn = http.client.HTTPConnection("127.0.0.1", self.g.port, timeout=10)
        try:
            for path, status in (("/nope", 404), ("/livez", 200), ("/v1/grasps", 405), ("/livez", 200)):
                conn.request("GET", path)
                r = conn.getresponse()
                resp = Response(r.status, r.getheaders(), r.read(), 0)
                OPENAPI.check("GET", path, resp)
                self.assertEqual(resp.status, status)
        finally:
            conn.close()

    def test_every_documented_operation_is_served(self):
        for path, item in OPENAPI.doc["paths"].items():
            concrete = path.replace("{contour_hash}", "sha256:" + "1" * 64)
            for method in item:
                r = self.g.request(method.upper(), concrete, body=b"{}" if method == "post" else None,
                                   headers={"Content-Type": "application/json"})
                self.assertNotIn(r.status, (404 if "{" not in path else 0, 405), f"{method} {path}")


def multipart_body(image, options=None, image_type="image/png"):
    boundary = "graspd-test-boundary-7"
    parts = [(b'Content-Disposition: form-data; name="image"; filename="part.png"\r\nContent-Type: '
              + image_type.encode() + b"\r\n\r\n" + image)]
    if options is not None:
        parts.append(b'Content-Disposition: form-data; name="options"\r\n\r\n' + json.dumps(options).encode())
    body = b"".join(b"--" + boundary.encode() + b"\r\n" + p + b"\r\n" for p in parts) + b"--" + boundary.encode() + b"--\r\n"
    return body, {"Content-Type": "multipart/form-data; boundary=" + boundary}


# ============================================================================= group: images

class ImageHook(ServerCase):
    """graspd_testhooks: the image_decoder hook with a test decoder ("square:N" images)."""

    BINARY = "testhooks"
    FLAGS = ("--workers", "2")

    def test_json_base64_image(self):
        img = base64.b64encode(b"square:280").decode()
        r = self.g.request("POST", "/v1/grasps", {"object": {"image": img, "pixels_per_mm": 4}, "search": {"step_deg": 30}})
        self.assertEqual(r.status, 200, r)
        self.assertEqual(r.json()["image"]["side_px"], 280)
        self.assertAlmostEqual(r.json()["object"]["centroid"][0], 35.0, places=9)  # 280 px / 4 px/mm / 2
        data_url = "data:image/png;base64," + img
        r2 = self.g.request("POST", "/v1/grasps", {"object": {"image": data_url, "pixels_per_mm": 4}, "search": {"step_deg": 30}})
        self.assertEqual(r2.status, 200, r2)
        self.assertEqual(r2.json()["cache"], "hit")  # the same square: the same contour
        self.assertEqual(r2.json()["image"]["media_type"], "image/png")
        bad = self.g.request("POST", "/v1/grasps", {"object": {"image": "***", "pixels_per_mm": 4}})
        self.assertEqual(bad.status, 400)
        self.assertEqual(bad.json()["pointer"], "/object/image")

    def test_raw_image_with_query_options(self):
        r = self.g.request("POST", "/v1/grasps?pixels_per_mm=4&step_deg=30&alternatives=2", b"square:240",
                           headers={"Content-Type": "image/png"})
        self.assertEqual(r.status, 200, r)
        self.assertEqual(r.json()["params"]["search"]["step_deg"], 30)
        self.assertEqual(r.json()["params"]["search"]["alternatives"], 2)
        self.assertEqual(r.json()["image"]["media_type"], "image/png")
        r = self.g.request("POST", "/v1/grasps?pixels_per_mm=4&colour=red", b"square:240", headers={"Content-Type": "image/png"})
        self.assertEqual(r.status, 400)
        self.assertIn("colour", r.json()["detail"])
        r = self.g.request("POST", "/v1/grasps", b"square:240", headers={"Content-Type": "image/png"})
        self.assertEqual(r.status, 422)
        self.assertEqual(r.json()["pointer"], "/image/pixels_per_mm")

    def test_multipart_image_and_options(self):
        body, headers = multipart_body(b"square:200", {"pixels_per_mm": 4, "search": {"step_deg": 30}, "deadline_ms": 20000})
        r = self.g.request("POST", "/v1/grasps", body, headers)
        self.assertEqual(r.status, 200, r)
        self.assertEqual(r.json()["image"]["side_px"], 200)
        self.assertEqual(len(r.json()["curve"]), 12)
        # The query string's flat names work in the options part too, each given once.
        body, headers = multipart_body(b"square:200", {"pixels_per_mm": 4, "step_deg": 30, "to_deg": 180})
        r = self.g.request("POST", "/v1/grasps", body, headers)
        self.assertEqual(r.status, 200, r)
        self.assertEqual([p["approach_deg"] for p in r.json()["curve"]], list(range(0, 181, 30)))
        body, headers = multipart_body(b"square:200", {"pixels_per_mm": 4, "step_deg": 30, "search": {"step_deg": 20}})
        r = self.g.request("POST", "/v1/grasps", body, headers)
        self.assertEqual(r.status, 400, r)
        self.assertIn("step_deg is given twice", r.json()["detail"])
        body, headers = multipart_body(b"square:200", {"object": {}})
        self.assertEqual(self.g.request("POST", "/v1/grasps", body, headers).status, 400)
        body, headers = multipart_body(b"not an image", {"pixels_per_mm": 4})
        r = self.g.request("POST", "/v1/grasps", body, headers)
        self.assertEqual(r.status, 422)
        self.assertEqual(problem_slug(r), "invalid-image")

    def test_a_handler_exception_is_a_generic_500(self):
        for body, headers in (
                (json.dumps({"object": {"image": base64.b64encode(b"throw").decode(), "pixels_per_mm": 4}}).encode(),
                 {"Content-Type": "application/json"}),
                (b"throw", {"Content-Type": "image/png"})):
            r = self.g.request("POST", "/v1/grasps", body, headers)
            self.assertEqual(r.status, 500)
            self.assertEqual(problem_slug(r), "internal-error")
            self.assertNotIn(b"secret", r.body)
            self.assertNotIn(b"deadbeef", r.body)
            self.assertIn(r.header("x-request-id"), r.json()["detail"])
            for name, values in r.headers.items():
                self.assertNotIn("secret", " ".join(values), name)
        self.assertEqual(self.g.request("GET", "/livez").status, 200)  # still serving


def read_shape_png(name):
    with open(os.path.join(os.path.dirname(ARGS.openapi), "..", "examples", "shapes", name), "rb") as f:
        return f.read()


def png_header(width, height):
    """A PNG whose IHDR claims width x height (and no pixel data)."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0))
            + chunk(b"IEND", b""))


class Images(ServerCase):
    """graspd itself: real image decoding (api/image.h) and the render routes (api/render.h)."""

    FLAGS = ("--workers", "2")

    def check_image_result(self, r, what):
        self.assertEqual(r.status, 200, (what, r))
        body = r.json()
        self.assertEqual(body["image"]["format"], "png", what)
        self.assertGreater(body["image"]["width_px"], 0, what)
        self.assertEqual(body["image"]["pixels_per_mm"], 4, what)
        self.assertIsInstance(body["warnings"], list, what)
        for g in [body["best"], *body["alternatives"]]:
            self.assertEqual(len(g["palm_px"]), 2, what)
            self.assertAlmostEqual(g["palm_px"][0], g["palm"]["x"] * 4, places=6)
            self.assertAlmostEqual(g["palm_px"][1], g["palm"]["y"] * 4, places=6)
        return body

    def test_png_raw_multipart_and_base64_plan_the_same_contour(self):
        png = read_shape_png("l_shape.png")
        raw = self.g.request("POST", "/v1/grasps?pixels_per_mm=4&step_deg=20&alternatives=2", png,
                             headers={"Content-Type": "image/png"})
        a = self.check_image_result(raw, "raw")
        self.assertEqual(len(a["alternatives"]), 2)
        body, headers = multipart_body(png, {"pixels_per_mm": 4, "search": {"step_deg": 20, "alternatives": 2}})
        b = self.check_image_result(self.g.request("POST", "/v1/grasps", body, headers), "multipart")
        req = {"object": {"image": base64.b64encode(png).decode(), "pixels_per_mm": 4},
               "search": {"step_deg": 20, "alternatives": 2}}
        c = self.check_image_result(self.g.request("POST", "/v1/grasps", req), "json")
        self.assertEqual(a["contour_hash"], b["contour_hash"])
        self.assertEqual(a["contour_hash"], c["contour_hash"])
        self.assertEqual(c["cache"], "hit")

    def test_fit_mm_scales_the_object(self):
        png = read_shape_png("disc.png")
        r = self.g.request("POST", "/v1/grasps?fit_mm=60&step_deg=30", png, headers={"Content-Type": "image/png"})
        self.assertEqual(r.status, 200, r)
        bbox = r.json()["object"]["bbox"]
        self.assertAlmostEqual(max(bbox[2] - bbox[0], bbox[3] - bbox[1]), 60, delta=2)

    def test_bad_images_get_their_statuses(self):
        png = read_shape_png("disc.png")
        cases = [
            ("truncated", png[: len(png) // 2], "image/png", 422, "invalid-image"),
            ("gif", b"GIF89a" + bytes(64), "image/png", 415, "unsupported-media-type"),
            ("huge", png_header(100000, 100000), "image/png", 413, "image-too-large"),
            ("mismatch", png, "image/jpeg", 415, "unsupported-media-type"),
        ]
        for name, data, ctype, status, slug in cases:
            r = self.g.request("POST", "/v1/grasps?pixels_per_mm=4", data, headers={"Content-Type": ctype})
            self.assertEqual(r.status, status, (name, r))
            self.assertEqual(problem_slug(r), slug, name)
            req = {"object": {"image": base64.b64encode(data).decode(), "pixels_per_mm": 4}}
            if name != "mismatch":  # base64 JSON declares no type
                r = self.g.request("POST", "/v1/grasps", req)
                self.assertEqual(r.status, status, ("json " + name, r))
        r = self.g.request("POST", "/v1/grasps", png, headers={"Content-Type": "image/png"})
        self.assertIn(r.status, (400, 422))  # no scale

    def test_render_routes_draw_the_cached_result(self):
        png = read_shape_png("rectangle.png")
        r = self.g.request("POST", "/v1/grasps?pixels_per_mm=4&step_deg=20&alternatives=2", png,
                           headers={"Content-Type": "image/png"})
        self.assertEqual(r.status, 200, r)
        h = r.json()["contour_hash"]
        r_plan = r.json()
        svg = self.g.request("GET", f"/v1/grasps/{h}/render.svg")
        self.assertEqual(svg.status, 200, svg)
        self.assertEqual(svg.header("content-type").split(";")[0], "image/svg+xml")
        root = ET.fromstring(svg.body)
        self.assertTrue(root.tag.endswith("svg"))
        ids = [e.get("id") for e in root.iter() if (e.get("id") or "").startswith("link-")]
        self.assertEqual(sorted(ids), [f"link-{k}" for k in range(6)])
        alt = self.g.request("GET", f"/v1/grasps/{h}/render.svg?grasp=1")
        self.assertEqual(alt.status, 200, alt)
        ET.fromstring(alt.body)
        self.assertEqual(self.g.request("GET", f"/v1/grasps/{h}/render.svg?grasp=9").status, 422)
        self.assertEqual(self.g.request("GET", f"/v1/grasps/{h}/render.svg?colour=red").status, 400)
        pic = self.g.request("GET", f"/v1/grasps/{h}/render.png")
        self.assertEqual(pic.status, 200)
        self.assertEqual(pic.header("content-type"), "image/png")
        self.assertEqual(pic.body[:8], b"\x89PNG\r\n\x1a\n")
        for name in ("curve.svg", "sheet.svg"):
            r = self.g.request("GET", f"/v1/grasps/{h}/{name}")
            self.assertEqual(r.status, 200, (name, r))
            self.assertTrue(ET.fromstring(r.body).tag.endswith("svg"), name)
        # The force space (Fig. 11): the circle's radius is the grasp's epsilon in drawing units.
        closure = r_plan["best"]["closure"]
        w = self.g.request("GET", f"/v1/grasps/{h}/wrench.svg")
        self.assertEqual(w.status, 200, w)
        self.assertEqual(w.header("content-type").split(";")[0], "image/svg+xml")
        by_id = {e.get("id"): e for e in ET.fromstring(w.body).iter() if e.get("id")}
        for panel, key in (("frictionless", "epsilon_frictionless"), ("friction", "epsilon")):
            self.assertIn(panel, by_id)
            if closure[key] > 0:
                scale = float(by_id[panel].get("data-px-per-unit"))
                self.assertAlmostEqual(float(by_id[panel + "-epsilon"].get("r")) / scale,
                                       closure[key], places=3)
        self.assertEqual(self.g.request("GET", f"/v1/grasps/{h}/wrench.svg?grasp=9").status, 422)
        # A polygon's result draws too; the RESULT answered carries no polygon of its own.
        p = self.g.request("POST", "/v1/grasps", plan_request(rectangle(70, 50), step=30))
        self.assertNotIn("polygon", p.json()["object"])
        self.assertEqual(self.g.request("GET", "/v1/grasps/" + p.json()["contour_hash"] + "/render.svg").status, 200)
        cached = self.g.request("GET", "/v1/grasps/" + p.json()["contour_hash"])
        self.assertNotIn("polygon", cached.json()["object"])

    def test_unknown_hash_is_404(self):
        for name in ("render.svg", "render.png", "curve.svg", "sheet.svg", "wrench.svg"):
            r = self.g.request("GET", "/v1/grasps/sha256:" + "0" * 64 + "/" + name)
            self.assertEqual(r.status, 404, name)
            self.assertEqual(problem_slug(r), "not-found")


# ============================================================================= group: cache

class Cache(ServerCase):
    FLAGS = ("--workers", "2", "--cache-entries", "16")

    def test_a_second_identical_request_is_a_hit_at_least_20x_faster(self):
        req = plan_request(rectangle(80, 30, 5, 5), step=1)
        miss = self.g.request("POST", "/v1/grasps", req)
        hits = [self.g.request("POST", "/v1/grasps", req) for _ in range(5)]
        self.assertEqual(miss.status, 200, miss)
        self.assertEqual(miss.json()["cache"], "miss")
        for h in hits:
            self.assertEqual(h.json()["cache"], "hit")
            self.assertEqual(h.json()["best"], miss.json()["best"])
            self.assertEqual(h.json()["curve"], miss.json()["curve"])
            self.assertEqual(h.header("etag"), miss.header("etag"))
        fastest_hit = min(h.elapsed for h in hits)
        median_hit = sorted(h.elapsed for h in hits)[2]
        print(f"\n  miss {miss.elapsed * 1e3:.1f} ms, hit median {median_hit * 1e3:.2f} ms "
              f"(x{miss.elapsed / median_hit:.0f})", file=sys.stderr)
        self.assertGreaterEqual(miss.elapsed / median_hit, 20)
        self.assertGreater(fastest_hit, 0)

    def test_a_translated_copy_hits_and_comes_back_in_its_own_frame(self):
        dx, dy = 1234.5, -678.25
        a = self.g.request("POST", "/v1/grasps", plan_request(disc(62, n=48), step=10))
        b = self.g.request("POST", "/v1/grasps", plan_request(disc(62, n=48, cx=dx, cy=dy), step=10))
        self.assertEqual(a.status, 200)
        self.assertEqual(b.status, 200)
        A, B = a.json(), b.json()
        self.assertEqual(B["cache"], "hit")
        self.assertEqual(A["contour_hash"], B["contour_hash"])
        self.assertNotEqual(a.header("etag"), b.header("etag"))  # another frame, another body
        self.assertEqual(A["curve"], B["curve"])
        for ga, gb in zip([A["best"]] + A["alternatives"], [B["best"]] + B["alternatives"]):
            self.assertAlmostEqual(gb["palm"]["x"] - ga["palm"]["x"], dx, places=6)
            self.assertAlmostEqual(gb["palm"]["y"] - ga["palm"]["y"], dy, places=6)
            self.assertEqual(gb["joints_deg"], ga["joints_deg"])
            for la, lb in zip(ga["links"], gb["links"]):
                for k in range(4):
                    self.assertAlmostEqual(lb["inner"][k][0] - la["inner"][k][0], dx, places=6)
                    self.assertAlmostEqual(lb["outer"][k][1] - la["outer"][k][1], dy, places=6)
                if la["contact"]:
                    self.assertAlmostEqual(lb["contact"]["center"][0] - la["contact"]["center"][0], dx, places=6)
        self.assertAlmostEqual(B["object"]["centroid"][0], dx, places=6)
        self.assertAlmostEqual(B["object"]["bbox"][1] - A["object"]["bbox"][1], dy, places=6)
        # Reversed and re-started: the same contour again.
        c = self.g.request("POST", "/v1/grasps", plan_request(list(reversed(disc(62, n=48)))[5:] + list(reversed(disc(62, n=48)))[:5], step=10))
        self.assertEqual(c.json()["cache"], "hit")

    def test_eight_identical_concurrent_requests_run_one_sweep(self):
        req = plan_request(rectangle(60, 45), step=2)
        before = self.g.metrics()
        with ThreadPoolExecutor(8) as pool:
            answers = list(pool.map(lambda _: self.g.request("POST", "/v1/grasps", req), range(8)))
        after = self.g.metrics()
        self.assertTrue(all(r.status == 200 for r in answers), answers)
        self.assertEqual(len({json.dumps(r.json()["best"]) for r in answers}), 1)
        sweeps = (metric(after, "graspd_sweeps_total", kind="plan", outcome="ok")
                  - metric(before, "graspd_sweeps_total", kind="plan", outcome="ok"))
        misses = metric(after, "graspd_cache_misses_total") - metric(before, "graspd_cache_misses_total")
        others = sum(metric(after, n) - metric(before, n) for n in ("graspd_cache_hits_total", "graspd_cache_shared_total"))
        self.assertEqual(sweeps, 1)
        self.assertEqual(misses, 1)
        self.assertEqual(others, 7)
        self.assertEqual(sum(r.json()["cache"] == "miss" for r in answers)
                         - (metric(after, "graspd_cache_shared_total") - metric(before, "graspd_cache_shared_total")), 1)

    def test_lru_evicts_past_the_entry_bound(self):
        first = self.g.request("POST", "/v1/grasps", plan_request(rectangle(50, 41), step=45)).json()["contour_hash"]
        self.assertEqual(self.g.request("GET", "/v1/grasps/" + first).status, 200)
        before = self.g.metrics()
        for k in range(17):
            self.assertEqual(self.g.request("POST", "/v1/grasps", plan_request(rectangle(51 + k, 42), step=45)).status, 200)
        after = self.g.metrics()
        self.assertEqual(self.g.request("GET", "/v1/grasps/" + first).status, 404)
        self.assertGreaterEqual(metric(after, "graspd_cache_evictions_total") - metric(before, "graspd_cache_evictions_total"), 1)
        self.assertEqual(metric(after, "graspd_cache_entries"), 16)
        self.assertGreater(metric(after, "graspd_cache_bytes"), 0)


# ============================================================================= group: load

class Load(ServerCase):
    FLAGS = ("--workers", "2")

    def test_64_concurrent_clients_with_mixed_requests(self):
        shapes = [rectangle(60 + 3 * k, 40 + 2 * k) for k in range(6)] + [disc(60 + k) for k in range(4)]
        h = self.g.request("POST", "/v1/grasps", plan_request(shapes[0], step=20)).json()["contour_hash"]
        pose = {"palm": {"x": 0, "y": -31, "angle_deg": 90}, "joints_deg": {"index": [10, 60, 70], "thumb": [55, 80]}}

        def client(i):
            out = []
            for j in range(4):
                kind = (i + j) % 8
                if kind in (0, 1, 2):
                    r = self.g.request("POST", "/v1/grasps", plan_request(shapes[(i * 3 + j) % len(shapes)], step=20))
                elif kind == 3:
                    r = self.g.request("POST", "/v1/grasps/evaluate", {"object": {"polygon": disc(60)}, "poses": [pose] * 3})
                elif kind == 4:
                    r = self.g.request("GET", "/v1/grasps/" + h)
                elif kind == 5:
                    r = self.g.request("GET", "/v1/hand")
                elif kind == 6:
                    r = self.g.request("POST", "/v1/grasps", plan_request(rectangle(70, 50), step=-1))
                else:
                    r = self.g.request("GET", "/readyz")
                out.append((kind, r))
            return out

        t0 = time.monotonic()
        with ThreadPoolExecutor(64) as pool:
            results = [x for batch in pool.map(client, range(64)) for x in batch]
        elapsed = time.monotonic() - t0
        self.assertEqual(len(results), 256)
        statuses = {}
        for kind, r in results:
            statuses[r.status] = statuses.get(r.status, 0) + 1
            if r.status >= 500:
                self.assertEqual(r.status, 503, r)
                self.assertIn(problem_slug(r), ("overloaded", "not-ready"), r)
                self.assertEqual(r.header("retry-after"), "1")
            elif kind == 6:
                self.assertEqual(r.status, 422)
            else:
                self.assertEqual(r.status, 200, (kind, r))
        print(f"\n  64 clients x 4 requests in {elapsed:.2f} s: {statuses}", file=sys.stderr)
        # The misses shed with 503 grow with a sweep's cost: several times more under the
        # sanitizers (make asan sets ASAN_OPTIONS), where 141 of 256 were answered 200.
        self.assertGreater(statuses.get(200, 0), 100 if "ASAN_OPTIONS" in os.environ else 150)


# ============================================================================= group: overload

class QueueFull(ServerCase):
    FLAGS = ("--workers", "1", "--queue-depth", "1")

    def test_a_full_queue_answers_503_with_retry_after_at_once(self):
        long = {}
        t = threading.Thread(target=lambda: long.setdefault("r", self.g.request("POST", "/v1/grasps",
                                                                                  long_request(step=0.02, deadline_ms=3000))))
        t.start()
        try:
            wait_until(lambda: sweeps_admitted(self.g) >= 1, 20, "the long sweep to be admitted")
            r = self.g.request("POST", "/v1/grasps", plan_request(rectangle(70, 50), step=30))
            self.assertEqual(r.status, 503, r)
            self.assertEqual(problem_slug(r), "overloaded")
            self.assertEqual(r.header("retry-after"), "1")
            print(f"\n  503 with the queue full in {r.elapsed * 1e3:.1f} ms", file=sys.stderr)
            self.assertLess(r.elapsed, 0.1)
            pose = {"palm": {"x": 0, "y": -31, "angle_deg": 90}, "joints_deg": {"index": [10, 60, 70], "thumb": [55, 80]}}
            r = self.g.request("POST", "/v1/grasps/evaluate", {"object": {"polygon": disc(60)}, "poses": [pose]})
            self.assertEqual(r.status, 503, r)
            ready = self.g.request("GET", "/readyz")
            self.assertEqual(ready.status, 503)
            self.assertIn("overloaded", ready.json()["detail"])
            self.assertEqual(self.g.request("GET", "/livez").status, 200)
            m = self.g.metrics()
            self.assertGreaterEqual(metric(m, "graspd_sweeps_rejected_total", reason="queue_full"), 2)
        finally:
            t.join()
        # The long sweep itself ran into its 3 s deadline: 503 cancelled.
        self.assertEqual(long["r"].status, 503, long["r"])
        self.assertEqual(problem_slug(long["r"]), "cancelled")
        wait_until(lambda: self.g.request("GET", "/readyz").status == 200, 10, "readiness to come back")
        self.assertEqual(self.g.request("POST", "/v1/grasps", plan_request(rectangle(70, 50), step=30)).status, 200)


class ClientShare(ServerCase):
    FLAGS = ("--workers", "1", "--queue-depth", "4", "--client-sweeps", "1")

    def test_one_client_past_its_share_gets_429_whatever_headers_it_sends(self):
        long = {}
        t = threading.Thread(target=lambda: long.setdefault("r", self.g.request("POST", "/v1/grasps",
                                                                                  long_request(step=0.02, deadline_ms=2000))))
        t.start()
        try:
            wait_until(lambda: sweeps_admitted(self.g) >= 1, 20, "the long sweep to be admitted")
            # Claims of another address are headers, not the connection's address.
            r = self.g.request("POST", "/v1/grasps", plan_request(rectangle(70, 50), step=30),
                               headers={"REMOTE_ADDR": "10.9.9.9", "X-Forwarded-For": "10.9.9.9", "X-Real-IP": "10.9.9.9"})
            self.assertEqual(r.status, 429, r)
            self.assertEqual(problem_slug(r), "too-many-requests")
            self.assertIn("127.0.0.1", r.json()["detail"])
            self.assertEqual(r.header("retry-after"), "1")
        finally:
            t.join()
        self.assertEqual(long["r"].status, 503)


# ============================================================================= group: lifecycle

class Token(ServerCase):
    ENV = {"GRASPD_API_TOKEN": "s3cret-token"}

    def test_bearer_token_on_v1_only(self):
        for path in ("/v1/hand", "/v1/grasps/sha256:" + "2" * 64):
            r = self.g.request("GET", path, auth=False)
            self.assertEqual(r.status, 401, path)
            self.assertEqual(r.header("www-authenticate"), 'Bearer realm="graspd"')
            r = self.g.request("GET", path, headers={"Authorization": "Bearer s3cret-tokeN"})
            self.assertEqual(r.status, 401, path)
            self.assertIn("not the one", r.json()["detail"])
        self.assertEqual(self.g.request("GET", "/v1/hand", headers={"Authorization": "Basic czNjcmV0"}).status, 401)
        r = self.g.request("POST", "/v1/grasps", plan_request(rectangle(70, 50), step=30), auth=False)
        self.assertEqual(r.status, 401)
        self.assertEqual(self.g.request("GET", "/v1/hand", headers={"Authorization": "Bearer s3cret-token"}).status, 200)
        self.assertEqual(self.g.request("GET", "/v1/hand", headers={"Authorization": "bearer s3cret-token"}).status, 200)
        r = self.g.request("POST", "/v1/grasps", plan_request(rectangle(70, 50), step=30),
                           headers={"Authorization": "Bearer s3cret-token"})
        self.assertEqual(r.status, 200)
        for path in ("/livez", "/readyz", "/metrics", "/openapi.json", "/"):
            self.assertEqual(self.g.request("GET", path, auth=False).status, 200, path)


class Shutdown(unittest.TestCase):
    def test_sigterm_during_a_sweep_lets_it_finish_and_exits_0(self):
        g = Graspd("--workers", "1", "--log-format", "json")
        long = {}
        t = threading.Thread(target=lambda: long.setdefault("r", g.request("POST", "/v1/grasps",
                                                                             long_request(step=0.1, deadline_ms=60000))))
        t.start()
        try:
            wait_until(lambda: sweeps_admitted(g) >= 1, 20, "the long sweep to be admitted")
            g.proc.send_signal(signal.SIGTERM)
            wait_until(lambda: g.request("GET", "/readyz").status == 503, 10, "readiness to go 503")
            ready = g.request("GET", "/readyz")
            self.assertIn("draining", ready.json()["detail"])
            r = g.request("POST", "/v1/grasps", plan_request(rectangle(70, 50), step=30))
            self.assertEqual(r.status, 503)
            self.assertEqual(problem_slug(r), "shutting-down")
            self.assertIsNone(g.proc.poll())  # still running: the sweep is in flight
        finally:
            t.join()
        self.assertEqual(long["r"].status, 200, long["r"])
        self.assertEqual(len(long["r"].json()["curve"]), 3591)  # 0, 0.1, ..., 359
        self.assertEqual(g.proc.wait(timeout=30), 0, g.log_text())
        # JSON access log: one object a line, with the request ids.
        lines = [json.loads(line) for line in g.log_text().splitlines() if line.startswith("{")]
        access = [x for x in lines if x["event"] == "access"]
        self.assertTrue(any(x["route"] == "/v1/grasps" and x["status"] == 200 and x["cache"] == "miss" for x in access))
        self.assertTrue(all({"request_id", "method", "route", "status", "bytes", "ms", "cache"} <= set(x) for x in access))
        self.assertTrue(any(x["event"] == "draining" for x in lines))

    def test_sigint_when_idle_exits_0(self):
        g = Graspd()
        self.assertEqual(g.stop(signal.SIGINT, timeout=30), 0)


class Configuration(unittest.TestCase):
    def run_graspd(self, *args, env=None):
        full_env = {k: v for k, v in os.environ.items() if not k.startswith("GRASPD_")}
        full_env.update(env or {})
        return subprocess.run([ARGS.graspd, *args], capture_output=True, text=True, timeout=30, env=full_env)

    def test_help_lists_every_flag_and_exits_0(self):
        p = self.run_graspd("--help")
        self.assertEqual(p.returncode, 0)
        for flag in ("--host", "--port", "--workers", "--queue-depth", "--cache-entries", "--cache-bytes",
                     "--max-body-bytes", "--deadline-ms", "--max-deadline-ms", "--api-token", "--log-format",
                     "--max-poses", "GRASPD_PORT", "default: 8080"):
            self.assertIn(flag, p.stdout)

    def test_bad_configuration_exits_2_with_a_message(self):
        for args, env, says in ((["--workers", "0"], None, "--workers must be in"),
                                (["--log-format", "xml"], None, "text or json"),
                                (["--frobnicate"], None, "unknown flag"),
                                ([], {"GRASPD_PORT": "http"}, "GRASPD_PORT expects a whole number"),
                                (["--deadline-ms", "90000"], None, "--max-deadline-ms")):
            p = self.run_graspd(*args, env=env)
            self.assertEqual(p.returncode, 2, args)
            self.assertIn(says, p.stderr)

    def test_a_port_in_use_exits_1(self):
        s = socket.socket()
        s.bind(("127.0.0.1", 0))
        s.listen(1)
        try:
            p = self.run_graspd("--port", str(s.getsockname()[1]))
            self.assertEqual(p.returncode, 1)
            self.assertIn("cannot listen", p.stderr)
        finally:
            s.close()


GROUPS = {
    "api": [Endpoints],
    "images": [ImageHook, Images],
    "cache": [Cache],
    "load": [Load],
    "overload": [QueueFull, ClientShare],
    "lifecycle": [Token, Shutdown, Configuration],
}


def run_cases(description, *cases, add_arguments=None):
    """The main() of a suite that reuses this harness: --graspd and --openapi (and what
    add_arguments(parser) adds), the cases run, exit status 0 only when they pass and at least one
    answer was checked against the OpenAPI document."""
    global ARGS
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--graspd", required=True)
    parser.add_argument("--openapi", required=True)
    if add_arguments is not None:
        add_arguments(parser)
    ARGS = parser.parse_args()
    suite = unittest.TestSuite(unittest.TestLoader().loadTestsFromTestCase(c) for c in cases)
    result = unittest.TextTestRunner(verbosity=2).run(suite)
    return 0 if result.wasSuccessful() and OPENAPI.checked > 0 else 1


def main():
    global ARGS
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--graspd", required=True)
    parser.add_argument("--testhooks", required=True)
    parser.add_argument("--openapi", required=True)
    parser.add_argument("--group", choices=sorted(GROUPS), action="append")
    parser.add_argument("unittest_args", nargs="*")
    ARGS = parser.parse_args()
    loader = unittest.TestLoader()
    suite = unittest.TestSuite()
    for group in ARGS.group or sorted(GROUPS):
        for case in GROUPS[group]:
            suite.addTests(loader.loadTestsFromTestCase(case))
    result = unittest.TextTestRunner(verbosity=2).run(suite)
    checked = OPENAPI.checked if OPENAPI else 0
    print(f"{checked} responses validated against the served OpenAPI document", file=sys.stderr)
    if result.wasSuccessful() and checked == 0 and result.testsRun:
        print("no response was validated", file=sys.stderr)
        return 1
    return 0 if result.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main())
