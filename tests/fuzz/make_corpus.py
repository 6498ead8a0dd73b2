#!/usr/bin/env python3
"""Writes the seed corpora of tests/fuzz/corpus/<target>/ (python3 stdlib only; rerun after a
change, commit the output). Seeds are small valid inputs plus a few near misses; crash inputs
that fuzzing found are kept beside them as crash-<what> files and never regenerated here."""

import json
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


def write(target, name, data):
    d = os.path.join(HERE, "corpus", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


# ---------------------------------------------------------------- images


def disc_mask(w, h, r):
    cx, cy = w / 2, h / 2
    return [[(x + 0.5 - cx) ** 2 + (y + 0.5 - cy) ** 2 <= r * r for x in range(w)] for y in range(h)]


def l_mask(w, h):
    return [[(x < w // 2 or y > h // 2) and 2 <= x < w - 2 and 2 <= y < h - 2 for x in range(w)]
            for y in range(h)]


def png(rows, color_type, bit_depth=8):
    """rows: lists of per-pixel tuples of samples."""
    h, w = len(rows), len(rows[0])
    raw = b""
    for r in rows:
        line = b""
        for px in r:
            for s in px:
                line += struct.pack(">H", s) if bit_depth == 16 else bytes([s])
        raw += b"\x00" + line

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(
            ">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    ihdr = struct.pack(">IIBBBBB", w, h, bit_depth, color_type, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw, 9)) +
            chunk(b"IEND", b""))


def bmp24(mask):
    h, w = len(mask), len(mask[0])
    stride = (3 * w + 3) & ~3
    pixels = b""
    for row in reversed(mask):  # bottom-up
        line = b"".join(b"\x20\x20\x20" if m else b"\xf0\xf0\xf0" for m in row)
        pixels += line + b"\x00" * (stride - len(line))
    info = struct.pack("<IiiHHIIiiII", 40, w, h, 1, 24, 0, len(pixels), 2835, 2835, 0, 0)
    head = b"BM" + struct.pack("<IHHI", 14 + len(info) + len(pixels), 0, 0, 14 + len(info))
    return head + info + pixels


def pgm(mask):
    h, w = len(mask), len(mask[0])
    return b"P5\n# seed\n%d %d\n255\n" % (w, h) + bytes(40 if m else 220 for row in mask for m in row)


def pbm_ascii(mask):
    h, w = len(mask), len(mask[0])
    return ("P1\n%d %d\n" % (w, h) + "\n".join(" ".join("1" if m else "0" for m in row)
                                                for row in mask) + "\n").encode()


def ppm(mask):
    h, w = len(mask), len(mask[0])
    return b"P6 %d %d 255\n" % (w, h) + b"".join(b"\xff\x00\x00" if m else b"\x00\x00\xff"
                                                 for row in mask for m in row)


def tiff_gray(mask):
    """Little-endian, uncompressed, one strip, 8-bit gray."""
    h, w = len(mask), len(mask[0])
    data = bytes(0 if m else 255 for row in mask for m in row)
    tags = [(256, 3, 1, w), (257, 3, 1, h), (258, 3, 1, 8), (259, 3, 1, 1), (262, 3, 1, 1),
            (273, 4, 1, 0), (277, 3, 1, 1), (278, 3, 1, h), (279, 4, 1, len(data))]
    ifd_offset = 8
    ifd_size = 2 + 12 * len(tags) + 4
    data_offset = ifd_offset + ifd_size
    ifd = struct.pack("<H", len(tags))
    for tag, typ, count, value in tags:
        if tag == 273:
            value = data_offset
        ifd += struct.pack("<HHI", tag, typ, count) + (struct.pack("<HH", value, 0) if typ == 3
                                                       else struct.pack("<I", value))
    ifd += struct.pack("<I", 0)
    return b"II*\x00" + struct.pack("<I", ifd_offset) + ifd + data


def images():
    disc = disc_mask(24, 24, 9)
    ell = l_mask(20, 16)
    gray = lambda mask: [[(30,) if m else (230,) for m in row] for row in mask]
    out = {
        "disc-gray.png": png(gray(disc), 0),
        "l-gray16.png": png([[(2000,) if m else (60000,) for m in row] for row in ell], 0, 16),
        "disc-rgba.png": png([[(200, 10, 10, 255 if m else 0) for m in row] for row in disc], 6),
        "l-rgb.png": png([[(250, 250, 250) if m else (5, 5, 5) for m in row] for row in ell], 2),
        "disc.bmp": bmp24(disc),
        "l.pgm": pgm(ell),
        "l.pbm": pbm_ascii(ell),
        "disc.ppm": ppm(disc),
        "disc.tif": tiff_gray(disc),
        "blank.png": png([[(255,)] * 8 for _ in range(8)], 0),
    }
    out["truncated.png"] = out["disc-gray.png"][:60]
    return out


# ---------------------------------------------------------------- requests

RECT = [[0, 0], [70, 0], [70, 50], [0, 50]]


def requests():
    return {
        "plan-rect.json": {"object": {"polygon": RECT}, "search": {"step_deg": 5}},
        "plan-full.json": {
            "object": {"polygon": [[0, 0], [6, 0], [6, 4], [3, 6], [0, 4]]}, "units": "cm",
            "search": {"from_deg": 10, "to_deg": 200, "step_deg": 2.5, "alternatives": 2},
            "raster": {"resolution_mm": 0.25, "coverage": "binary", "supersample": 4},
            "generator": {"implementation": "literal"}, "closure": {"mu": 0.3},
            "hand": {"strip_mm": 8, "joint_limits_deg": {"index_distal": [0, 90]}},
            "quality": {"angle_unit": "deg"}},
        "evaluate.json": {
            "object": {"polygon": RECT},
            "poses": [{"palm": {"x": 35, "y": -20, "theta_deg": 90},
                       "joints_deg": {"index_proximal": 30, "index_middle": 40}}]},
        "quality.json": {"contacts": [{"point": [0, 1], "normal": [0, -1]},
                                      {"point": [0, -1], "normal": [0, 1]},
                                      {"point": [1, 0], "normal": [-1, 0]}], "mu": 0.5},
        "image-options.json": {"image": {"pixels_per_mm": 4, "polarity": "dark_on_light",
                                         "threshold": 128, "min_speck_px": 10}},
        "typo.json": {"object": {"polygon": RECT}, "serch": {"step_deg": 5}},
        "degenerate.json": {"object": {"polygon": [[0, 0], [1, 1], [2, 2]]}},
    }


def raw_requests():
    return {
        "duplicate-key.json": '{"object": {"polygon": [[0,0],[1,0],[0,1]]}, "object": {}}',
        "deep.json": "[" * 70 + "]" * 70,
        "utf8.json": '{"\u00e9tape": 1, "object": {"polygon": "\u2603"}}',
        "numbers.json": '{"object": {"polygon": [[1e308, -1e308], [0, 5e-324], [1, 1]]}}',
    }


# ---------------------------------------------------------------- multipart


def multipart(boundary, parts, content_type=None):
    body = b""
    for name, filename, ctype, data in parts:
        body += b"--" + boundary + b"\r\n"
        disp = b'Content-Disposition: form-data; name="' + name + b'"'
        if filename:
            disp += b'; filename="' + filename + b'"'
        body += disp + b"\r\n"
        if ctype:
            body += b"Content-Type: " + ctype + b"\r\n"
        body += b"\r\n" + data + b"\r\n"
    body += b"--" + boundary + b"--\r\n"
    ct = content_type or b"multipart/form-data; boundary=" + boundary
    return ct + b"\n" + body


def multiparts(imgs):
    opts = json.dumps({"pixels_per_mm": 0.5, "search": {"step_deg": 90}}).encode()
    return {
        "image-only": multipart(b"XyZ", [(b"image", b"d.png", b"image/png", imgs["disc-gray.png"])]),
        "image-options": multipart(b"----graspd7", [
            (b"image", b"l.pgm", b"image/x-portable-anymap", imgs["l.pgm"]),
            (b"options", None, b"application/json", opts)]),
        "quoted-boundary": multipart(b"a b", [(b"image", b"d.bmp", None, imgs["disc.bmp"])],
                                     b'multipart/form-data; boundary="a b"'),
        "unknown-part": multipart(b"B", [(b"picture", b"x.png", b"image/png", b"\x89PNG")]),
        "bad-options": multipart(b"B", [(b"image", b"t.tif", b"image/tiff", imgs["disc.tif"]),
                                        (b"options", None, None, b'{"object": 1}')]),
        "no-close": b"multipart/form-data; boundary=Q\n--Q\r\nContent-Disposition: form-data; "
                    b'name="image"\r\n\r\nabc',
    }


def raster_seeds():
    # Raw bytes for FuzzedDataProvider: any bytes are valid; a few of different lengths.
    return {
        "zeros-64": bytes(64),
        "ramp-128": bytes(range(128)),
        "ff-96": b"\xff" * 96,
        "mixed-200": bytes((k * 37 + 11) % 256 for k in range(200)),
    }


def main():
    imgs = images()
    for name, data in imgs.items():
        write("fuzz_image", name, data)
    for name, req in requests().items():
        write("fuzz_request", name, json.dumps(req))
    for name, text in raw_requests().items():
        write("fuzz_request", name, text)
    for name, data in multiparts(imgs).items():
        write("fuzz_multipart", name, data)
    for name, data in raster_seeds().items():
        write("fuzz_raster", name, data)


if __name__ == "__main__":
    main()
