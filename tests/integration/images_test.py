#!/usr/bin/env python3
"""Integration tests of image inputs to POST /v1/grasps: base64 in JSON, raw image bodies with query
options and multipart, through graspd_testhooks' test decoder ("square:N" images, a decoder that
throws) and through graspd's own decoder (examples/shapes/*.png; truncated, unsupported, huge and
mismatched images), against the real binaries on an ephemeral loopback port (graspd_harness).

  images_test.py --graspd build/release/server/graspd --testhooks build/release/tests/integration/graspd_testhooks
                 --openapi server/openapi.json
"""

import base64
import json
import random
import sys

import graspd_harness as gt
from graspd_harness import problem_slug, ServerCase, multipart_body, read_shape_png, png_header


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

    def test_json_base64_image_is_evaluated_as_its_outline(self):
        img = base64.b64encode(b"square:280").decode()  # a 70 mm square at 4 px/mm
        poses = [{"palm": {"x": 35, "y": -4, "angle_deg": 90},
                  "joints_deg": {"index": [0, 60, 80], "thumb": [30, 85]}}]
        r = self.g.request("POST", "/v1/grasps/evaluate",
                           {"object": {"image": img, "pixels_per_mm": 4}, "poses": poses, "deadline_ms": 20000})
        self.assertEqual(r.status, 200, r)
        self.assertEqual(r.json()["image"]["side_px"], 280)
        square = [[0, 0], [70, 0], [70, 70], [0, 70]]
        p = self.g.request("POST", "/v1/grasps/evaluate", {"object": {"polygon": square}, "poses": poses})
        self.assertEqual(p.status, 200, p)
        self.assertNotIn("image", p.json())
        self.assertEqual(r.json()["contour_hash"], p.json()["contour_hash"])
        self.assertEqual(r.json()["grasps"], p.json()["grasps"])
        # (A scene's "objects": "all" is refused here too: scenes_test, with graspd's own decoder.)
        for body, pointer in (({"object": {"image": img, "polygon": square}, "poses": poses}, "/object"),
                              ({"object": {"image": "***"}, "poses": poses}, "/object/image"),
                              ({"object": {"image": img, "pixels_per_mm": 4}, "poses": poses, "units": "cm"},
                               "/units")):
            bad = self.g.request("POST", "/v1/grasps/evaluate", body)
            self.assertIn(bad.status, (400, 422), (body, bad))
            self.assertEqual(bad.json()["pointer"], pointer, body)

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


def ppm_rectangle(x0, y0, seed, w=400, h=300, size=(280.0, 200.0)):
    """A binary PPM of a dark rectangle (its corner at x0, y0 px, edges anti-aliased by area) on a
    light background with +-3 grey levels of noise."""
    rnd = random.Random(seed)
    x1, y1 = x0 + size[0], y0 + size[1]

    def cover(a, lo, hi):
        return max(0.0, min(a + 1, hi) - max(a, lo))

    out = bytearray()
    for r in range(h):
        cy = cover(r, y0, y1)
        for c in range(w):
            k = cy * cover(c, x0, x1)
            v = max(0, min(255, round(235 * (1 - k) + 20 * k) + rnd.randint(-3, 3)))
            out += bytes((v, v, v))
    return b"P6 %d %d 255\n" % (w, h) + bytes(out)


class Images(ServerCase):
    """graspd itself: real image decoding (api/image.h)."""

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

    def test_a_byte_identical_body_is_an_exact_hit_and_so_is_a_similar_hits_repeat(self):
        a = ppm_rectangle(60.0, 50.0, seed=1)
        b = ppm_rectangle(60.3, 50.2, seed=2)  # the same part seen again, a third of a pixel off
        path = "/v1/grasps?pixels_per_mm=4&step_deg=10"
        headers = {"Content-Type": "image/x-portable-pixmap"}
        first = self.g.request("POST", path, a, headers)
        self.assertEqual(first.status, 200, first)
        self.assertEqual(first.json()["cache"], "miss")
        again = self.g.request("POST", path, a, headers)
        self.assertEqual(again.json()["cache"], "hit")
        self.assertEqual(again.json()["best"], first.json()["best"])
        self.assertEqual(again.json()["image"], first.json()["image"])
        seen = self.g.request("POST", path, b, headers)
        self.assertEqual(seen.status, 200, seen)
        self.assertEqual(seen.json()["cache"], "similar")
        repeat = self.g.request("POST", path, b, headers)
        self.assertEqual(repeat.json()["cache"], "hit")
        self.assertEqual(repeat.json()["similar"], seen.json()["similar"])
        self.assertEqual(repeat.json()["best"], seen.json()["best"])
        # Another query is another answer: the key holds it.
        other = self.g.request("POST", path + "&alternatives=0", b, headers)
        self.assertEqual(other.status, 200, other)
        self.assertEqual(len(other.json()["alternatives"]), 0)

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


if __name__ == "__main__":
    sys.exit(gt.run_cases(__doc__, ImageHook, Images, add_arguments=lambda p: p.add_argument("--testhooks", required=True)))
