#!/usr/bin/env python3
"""Scenes over HTTP: a picture of three parts 12 mm apart planned with ?objects=all (raw body),
"objects": "all" in a JSON object.image and in a multipart options part; the answer's parts in
pick order, each with its neighbours as obstacles and its own cache entry; the largest-only
default unchanged; objects=bogus a 400; the clearing order (order=clearing) and its checks; a scene
past its deadline answering the parts planned in time. The real graspd and image decoder (graspd_harness:
every answer validated against the served OpenAPI document).
"""

import base64
import json
import re
import struct
import sys
import unittest
import zlib

import graspd_harness as gt

PPM = 2  # px per mm


def png(width, height, pixel):
    """An 8-bit greyscale PNG; pixel(x, y) -> 0..255."""
    rows = b"".join(b"\x00" + bytes(pixel(x, y) for x in range(width)) for y in range(height))

    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(rows))
            + chunk(b"IEND", b""))


# Three dark rectangles on white (mm): 50 x 30, 40 x 34, 44 x 30, 12 mm apart along x.
PARTS = [(10, 20, 50, 30), (72, 18, 40, 34), (124, 20, 44, 30)]


def three_parts():
    def pixel(x, y):
        cx, cy = (x + 0.5) / PPM, (y + 0.5) / PPM
        return 0 if any(px <= cx <= px + w and py <= cy <= py + h for px, py, w, h in PARTS) else 255
    return png(180 * PPM, 70 * PPM, pixel)


def rectangles(parts, width_mm, height_mm):
    """Dark rectangles (x, y, w, h in mm) on white at PPM."""
    def pixel(x, y):
        cx, cy = (x + 0.5) / PPM, (y + 0.5) / PPM
        return 0 if any(px <= cx <= px + w and py <= cy <= py + h for px, py, w, h in parts) else 255
    return png(int(width_mm * PPM), int(height_mm * PPM), pixel)


def rectangles_fast(parts, width_mm, height_mm):
    """The same picture as rectangles(), filled row by row (for pictures of many parts)."""
    w, h = int(width_mm * PPM), int(height_mm * PPM)
    rows = [bytearray(b"\xff" * w) for _ in range(h)]
    for px, py, pw, ph in parts:
        x0, x1 = int(px * PPM), int((px + pw) * PPM)
        for y in range(int(py * PPM), int((py + ph) * PPM)):
            rows[y][x0:x1] = b"\x00" * (x1 - x0)
    raw = b"".join(b"\x00" + bytes(r) for r in rows)

    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    ihdr = struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw))
            + chunk(b"IEND", b""))


def inside(poly, p):
    x, y = p
    ins = False
    j = len(poly) - 1
    for i in range(len(poly)):
        (xi, yi), (xj, yj) = poly[i], poly[j]
        if (yi > y) != (yj > y) and x < xi + (y - yi) * (xj - xi) / (yj - yi):
            ins = not ins
        j = i
    return ins


def link_meets(link, poly):
    """A 0.25 mm grid over the link's rectangle (both strips) against a polygon."""
    a, b, c = link["outer"][3], link["outer"][2], link["inner"][2]
    n = 40
    for s in range(n + 1):
        for t in range(9):
            p = (a[0] + s / n * (b[0] - a[0]) + t / 8 * (c[0] - b[0]),
                 a[1] + s / n * (b[1] - a[1]) + t / 8 * (c[1] - b[1]))
            if inside(poly, p):
                return True
    return False


class Scenes(gt.ServerCase):
    FLAGS = ("--workers", "2")
    IMAGE = three_parts()

    def check_scene(self, r, what):
        self.assertEqual(r.status, 200, f"{what}: {r}")
        parts = r.json()["objects"]
        self.assertEqual(len(parts), 3, what)
        qs = [p["best"]["q"] for p in parts]
        self.assertEqual(qs, sorted(qs, reverse=True), what)
        self.assertEqual(len({p["contour_hash"] for p in parts}), 3, what)
        for k, part in enumerate(parts):
            self.assertTrue(part["best"]["feasible"], what)
            self.assertEqual(len(part["obstacles"]), 2, what)
            for g in [part["best"]] + part["alternatives"]:
                for j, other in enumerate(parts):
                    if j == k:
                        continue
                    for link in g["links"]:
                        self.assertFalse(link_meets(link, other["image"]["polygon"]),
                                         f"{what}: part {k} link {link['name']} meets part {j}")
        return parts

    def test_raw_body_with_objects_all(self):
        r = self.g.request("POST", "/v1/grasps?pixels_per_mm=2&step_deg=5&objects=all", self.IMAGE,
                           headers={"Content-Type": "image/png"})
        parts = self.check_scene(r, "raw")
        # The same scene again: every part from the cache.
        r = self.g.request("POST", "/v1/grasps?pixels_per_mm=2&step_deg=5&objects=all", self.IMAGE,
                           headers={"Content-Type": "image/png"})
        again = self.check_scene(r, "raw again")
        self.assertEqual([p["cache"] for p in again], ["hit"] * 3)
        self.assertEqual([p["contour_hash"] for p in again], [p["contour_hash"] for p in parts])

    def test_json_and_multipart(self):
        body = {"object": {"image": base64.b64encode(self.IMAGE).decode(), "pixels_per_mm": PPM,
                           "objects": "all"}, "search": {"step_deg": 5}}
        self.check_scene(self.g.request("POST", "/v1/grasps", body), "json")
        mp = gt.multipart_body(self.IMAGE, {"image": {"pixels_per_mm": PPM, "objects": "all"},
                                            "search": {"step_deg": 5}})
        self.check_scene(self.g.request("POST", "/v1/grasps", mp[0], headers=mp[1]), "multipart")
        # Evaluate scores poses of one object: the same image object is no scene there.
        pose = {"palm": {"x": 0, "y": -30, "angle_deg": 90}, "joints_deg": {"index": [0, 60, 80], "thumb": [30, 85]}}
        r = self.g.request("POST", "/v1/grasps/evaluate", {"object": body["object"], "poses": [pose]})
        self.assertEqual(r.status, 422, r)
        self.assertEqual(r.json()["pointer"], "/object/objects")

    def test_largest_is_the_default_and_bogus_is_refused(self):
        r = self.g.request("POST", "/v1/grasps?pixels_per_mm=2&step_deg=30", self.IMAGE,
                           headers={"Content-Type": "image/png"})
        self.assertEqual(r.status, 200)
        self.assertNotIn("objects", r.json())
        self.assertIn("3 objects found", r.json()["warnings"][0])
        r = self.g.request("POST", "/v1/grasps?pixels_per_mm=2&objects=bogus", self.IMAGE,
                           headers={"Content-Type": "image/png"})
        self.assertEqual(r.status, 400, r)
        self.assertEqual(r.json()["type"], "/problems/invalid-request")

    def test_a_part_too_small_for_the_hand_is_left_out_with_a_warning(self):
        # The third part, 5 x 5 mm (100 px, above min_speck_px), is below the hand's 6 mm.
        image = rectangles([(10, 20, 50, 30), (72, 18, 40, 34), (130, 30, 5, 5)], 180, 70)
        r = self.g.request("POST", "/v1/grasps?pixels_per_mm=2&step_deg=30&objects=all", image,
                           headers={"Content-Type": "image/png"})
        self.assertEqual(r.status, 200, r)
        body = r.json()
        self.assertEqual(len(body["objects"]), 2, body["warnings"])
        self.assertEqual(len(body["warnings"]), 1, body["warnings"])
        self.assertIn("part 2 (by area, largest 0) was not planned", body["warnings"][0])
        self.assertIn("the smallest this hand and resolution plan is 6 mm", body["warnings"][0])
        for part in body["objects"]:
            self.assertEqual(len(part["obstacles"]), 2, "the small part is still an obstacle")

    def test_an_image_answer_keeps_the_plans_warnings_after_the_images(self):
        # A part at the left border, boxed in by obstacles 1 mm away: the hand cannot envelop it.
        image = rectangles([(0, 10, 50, 30)], 80, 60)
        obstacles = [[[51, 0], [80, 0], [80, 60], [51, 60]], [[0, 41], [50, 41], [50, 60], [0, 60]],
                     [[0, 0], [50, 0], [50, 9], [0, 9]]]
        body = {"object": {"image": base64.b64encode(image).decode(), "pixels_per_mm": PPM},
                "obstacles": obstacles, "search": {"step_deg": 30}}
        r = self.g.request("POST", "/v1/grasps", body)
        self.assertEqual(r.status, 200, r)
        out = r.json()
        self.assertFalse(out["best"]["enveloping"])
        self.assertEqual(out["image"]["warnings"],
                         ["the object touches the image border (left): it may be cut off"])
        self.assertEqual(out["warnings"][0], out["image"]["warnings"][0])
        self.assertEqual(len(out["warnings"]), 2, out["warnings"])
        self.assertTrue(out["warnings"][1].startswith("no enveloping grasp"), out["warnings"][1])


    def test_clearing_order(self):
        path = "/v1/grasps?pixels_per_mm=2&step_deg=15&objects=all"
        plain = self.g.request("POST", path, self.IMAGE, headers={"Content-Type": "image/png"})
        by_q = self.g.request("POST", path + "&order=q", self.IMAGE,
                              headers={"Content-Type": "image/png"})
        self.assertEqual(plain.status, 200, plain)
        self.assertEqual(by_q.status, 200, by_q)

        def same(body):
            return [{k: v for k, v in p.items() if k not in ("timing_ms", "cache", "request_id")}
                    for p in body["objects"]]
        self.assertEqual(same(by_q.json()), same(plain.json()), "order=q is the default")
        r = self.g.request("POST", path + "&order=clearing", self.IMAGE,
                           headers={"Content-Type": "image/png"})
        self.assertEqual(r.status, 200, r)
        parts = r.json()["objects"]
        self.assertEqual(len(parts), 3)
        self.assertEqual(sorted(p["part"] for p in parts), [0, 1, 2])
        for k, part in enumerate(parts):
            if "pick" not in part:
                continue
            self.assertEqual(part["pick"], k)
            self.assertTrue(all(0 <= g < k for g in part["assumed_gone"]), part["assumed_gone"])
            # Planned with only the parts not yet picked: clear of those, the others not obstacles.
            self.assertEqual(len(part.get("obstacles", [])), 2 - len(part["assumed_gone"]))
            for j in range(k + 1, len(parts)):
                for link in part["best"]["links"]:
                    self.assertFalse(link_meets(link, parts[j]["image"]["polygon"]),
                                     f"pick {k} link {link['name']} meets part {j}")
        self.assertIn("pick", parts[0])
        self.assertEqual(parts[0]["assumed_gone"], [])
        # The JSON and multipart options take it too.
        body = {"object": {"image": base64.b64encode(self.IMAGE).decode(), "pixels_per_mm": PPM,
                           "objects": "all", "order": "clearing"}, "search": {"step_deg": 15}}
        j = self.g.request("POST", "/v1/grasps", body)
        self.assertEqual(j.status, 200, j)
        self.assertEqual([p["contour_hash"] for p in j.json()["objects"]],
                         [p["contour_hash"] for p in parts])
        mp = gt.multipart_body(self.IMAGE, {"image": {"pixels_per_mm": PPM, "objects": "all"},
                                            "order": "clearing", "search": {"step_deg": 15}})
        m = self.g.request("POST", "/v1/grasps", mp[0], headers=mp[1])
        self.assertEqual(m.status, 200, m)
        self.assertEqual([p.get("pick") for p in m.json()["objects"]],
                         [p.get("pick") for p in parts])

    def test_order_is_checked(self):
        r = self.g.request("POST", "/v1/grasps?pixels_per_mm=2&objects=all&order=first",
                           self.IMAGE, headers={"Content-Type": "image/png"})
        self.assertEqual(r.status, 400, r)
        self.assertEqual(r.json()["pointer"], "/object/order")
        r = self.g.request("POST", "/v1/grasps?pixels_per_mm=2&order=clearing", self.IMAGE,
                           headers={"Content-Type": "image/png"})
        self.assertEqual(r.status, 422, r)
        self.assertEqual(r.json()["pointer"], "/object/order")
        self.assertIn("objects", r.json()["detail"])


# Many parts of distinct sizes (so no two share a contour_hash), 10 mm apart: a grid of N.
COLUMNS, ROWS = 8, 6


def many_parts():
    parts = []
    for k in range(COLUMNS * ROWS):
        w, h = 20 + (k % 7), 14 + (k % 5) + 0.5 * (k // 7)
        parts.append((10 + (k % COLUMNS) * 38, 10 + (k // COLUMNS) * 32, w, h))
    return parts, 10 + COLUMNS * 38, 10 + ROWS * 32


class SceneDeadline(gt.ServerCase):
    """A scene past its deadline answers the parts planned in time and names the others."""
    FLAGS = ("--workers", "2")

    def test_a_scene_past_its_deadline_answers_what_it_planned(self):
        parts, w, h = many_parts()
        image = rectangles_fast(parts, w, h)
        n = len(parts)
        two = rectangles_fast(parts[:2], w, h)
        # Each order with its own step, so that the second finds none of the first's plans cached.
        for order, step in (("q", 10), ("clearing", 12)):
            query = f"/v1/grasps?pixels_per_mm=2&step_deg={step}&objects=all"
            # The longest sweep of two of these parts alone sets the scale: n parts on 2 workers
            # need at least n / 2 such sweeps; the deadline allows 8 (a third of what all need).
            r = self.g.request("POST", query, two, headers={"Content-Type": "image/png"})
            self.assertEqual(r.status, 200, r)
            sweep = max(p["timing_ms"]["sweep"] for p in r.json()["objects"])
            deadline = max(50, int(8 * sweep))
            r = self.g.request("POST", f"{query}&order={order}&deadline_ms={deadline}", image,
                               headers={"Content-Type": "image/png"})
            self.assertEqual(r.status, 200, f"{order}: {r}")
            body = r.json()
            planned = len(body["objects"])
            self.assertGreater(planned, 0, order)
            self.assertLess(planned, n, f"{order}: all {n} parts fit in {deadline} ms")
            print(f"{order}: {planned} of {n} parts in {deadline} ms", file=sys.stderr)
            missed = [w for w in body["warnings"] if "parts were not planned" in w]
            self.assertEqual(len(missed), 1, body["warnings"])
            self.assertTrue(missed[0].startswith(f"{n - planned} of {n} parts were not planned"),
                            missed[0])
            self.assertIn("deadline", missed[0])
            named = [int(x) for x in re.findall(r"part (\d+) at \(", missed[0])]
            self.assertEqual(len(named), n - planned, missed[0])
            if order == "clearing":
                answered = {p["part"] for p in body["objects"]}
                self.assertEqual(sorted(answered | set(named)), list(range(n)))
                self.assertFalse(answered & set(named))


def main():
    return gt.run_cases(__doc__, Scenes, SceneDeadline)


if __name__ == "__main__":
    sys.exit(main())
