"""The harness of graspd's integration suites (tests/integration/*_test.py): the real binary on an
ephemeral loopback port, spoken to over HTTP.

Each test class (ServerCase) starts the graspd it needs with --port 0, reads the port from its
stdout, waits for /readyz, runs, and ends it with SIGTERM, expecting exit status 0. Every response
a suite receives is validated against the OpenAPI document the server serves (jsonschema, draft
2020-12, $refs resolved within the document), and none may carry an EXCEPTION_WHAT header.
run_cases() is a suite's main().

Only the Python standard library and python3-jsonschema (Debian) are used.
"""

import argparse
import http.client
import importlib.metadata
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
import zlib

import jsonschema

from graspd_proc import read_listen_port, wait_ready_line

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
    """A sweep of seconds on one worker: a 150 mm disc at a fine step, every approach."""
    r = plan_request(disc(150, n=128), step=step, deadline_ms=deadline_ms)
    r["search"]["mode"] = "exhaustive"
    return r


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
        """Waits for the process's `graspd ready` line: the warm-up plan has run."""
        try:
            wait_ready_line(self.proc, timeout)
        except AssertionError as e:
            raise AssertionError(f"{e}; log:\n{self.log_text()}") from None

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


class LongSweep:
    """A long plan (long_request) on a thread of its own, waited for until graspd has admitted it:
    `with LongSweep(g, step, deadline_ms) as long: ...`, then long.answer (the thread is joined on
    the way out of the block, whatever the block raised)."""

    def __init__(self, g, step, deadline_ms):
        self.g = g
        self.answer = None
        self._body = long_request(step=step, deadline_ms=deadline_ms)
        self._thread = threading.Thread(target=self._run)

    def _run(self):
        self.answer = self.g.request("POST", "/v1/grasps", self._body)

    def __enter__(self):
        self._thread.start()
        try:
            wait_until(lambda: sweeps_admitted(self.g) >= 1, 20, "the long sweep to be admitted")
        except BaseException:
            self._thread.join()
            raise
        return self

    def __exit__(self, *exc):
        self._thread.join()
        return False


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


def multipart_body(image, options=None, image_type="image/png"):
    boundary = "graspd-test-boundary-7"
    parts = [(b'Content-Disposition: form-data; name="image"; filename="part.png"\r\nContent-Type: '
              + image_type.encode() + b"\r\n\r\n" + image)]
    if options is not None:
        parts.append(b'Content-Disposition: form-data; name="options"\r\n\r\n' + json.dumps(options).encode())
    body = b"".join(b"--" + boundary.encode() + b"\r\n" + p + b"\r\n" for p in parts) + b"--" + boundary.encode() + b"--\r\n"
    return body, {"Content-Type": "multipart/form-data; boundary=" + boundary}


def read_shape_png(name):
    with open(os.path.join(os.path.dirname(ARGS.openapi), "..", "examples", "shapes", name), "rb") as f:
        return f.read()


def png_header(width, height):
    """A PNG whose IHDR claims width x height (and no pixel data)."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0))
            + chunk(b"IEND", b""))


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
    checked = OPENAPI.checked if OPENAPI else 0
    print(f"{checked} responses validated against the served OpenAPI document", file=sys.stderr)
    if result.wasSuccessful() and checked == 0:
        print("no response was validated", file=sys.stderr)
    return 0 if result.wasSuccessful() and checked > 0 else 1
