"""Shared by the integration scripts: the port a graspd started with --port 0 reports."""

import os
import re
import select
import time


def read_listen_port(proc, timeout):
    """Reads graspd's first stdout line, `graspd listening on 127.0.0.1:PORT`; None if absent.

    Returns (port or None, the line read)."""
    deadline, line = time.monotonic() + timeout, b""
    while time.monotonic() < deadline and not line.endswith(b"\n"):
        r, _, _ = select.select([proc.stdout], [], [], 0.1)
        if r:
            chunk = os.read(proc.stdout.fileno(), 1)
            if not chunk:
                break
            line += chunk
    m = re.fullmatch(rb"graspd listening on 127\.0\.0\.1:(\d+)\n", line)
    return (int(m.group(1)) if m else None), line
