"""Shared by the integration scripts: what graspd reports on stdout, a line each: the port it
listens on (`graspd listening on HOST:PORT`, also with --port 0), then `graspd ready` once
/readyz answers 200 (the warm-up plan has run)."""

import os
import re
import select
import time


def read_line(proc, timeout):
    """The next stdout line of proc (b"" at end of file, a partial line at the timeout)."""
    deadline, line = time.monotonic() + timeout, b""
    while not line.endswith(b"\n"):
        left = deadline - time.monotonic()
        if left <= 0:
            break
        r, _, _ = select.select([proc.stdout], [], [], left)
        if r:
            chunk = os.read(proc.stdout.fileno(), 1)
            if not chunk:
                break
            line += chunk
    return line


def read_listen_port(proc, timeout):
    """Reads graspd's first stdout line, `graspd listening on 127.0.0.1:PORT`; None if absent.

    Returns (port or None, the line read)."""
    line = read_line(proc, timeout)
    m = re.fullmatch(rb"graspd listening on 127\.0\.0\.1:(\d+)\n", line)
    return (int(m.group(1)) if m else None), line


def wait_ready_line(proc, timeout):
    """Waits for graspd's `graspd ready` line (after the listening line); the line read."""
    line = read_line(proc, timeout)
    if line != b"graspd ready\n":
        raise AssertionError(f"graspd did not report ready within {timeout} s: got {line!r}")
    return line
