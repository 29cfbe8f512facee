#!/usr/bin/python3
"""Loads a romopt viewer page in headless Chromium and reports what the page drew.

usage: page_check.py CHROMIUM PAGE WORKDIR

Two runs of the browser (software WebGL, a fresh profile in WORKDIR each):
  1. --dump-dom of PAGE#romopt-test: the page writes <pre id="romopt-test"> with the errors it
     caught (window.onerror, console.error) and window.romoptPose(t, i) at every frame of every
     motion;
  2. --screenshot of PAGE#romopt-test&t=<middle>: a PNG, decoded here (standard library only)
     into its size, its number of distinct colours and the fraction of pixels that differ from
     the most common colour.
Prints one JSON object: {"page": <the page's test output>, "screenshot": {...},
"console": [browser log lines about uncaught errors]}. Exit 0 when both runs produced their output.
"""
import html
import json
import os
import re
import struct
import subprocess
import sys
import zlib
from collections import Counter

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
         "--no-first-run", "--disable-extensions", "--mute-audio", "--hide-scrollbars", "--allow-file-access-from-files",
         "--enable-logging=stderr", "--v=0"]


def browser(chromium, workdir, name, extra, url):
    profile = os.path.join(workdir, "profile-" + name)
    os.makedirs(profile, exist_ok=True)
    cmd = [chromium] + FLAGS + ["--user-data-dir=" + profile] + extra + [url]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=90)


def png_pixels(path):
    """(width, height, list of (r, g, b)) of an 8-bit RGB or RGBA PNG."""
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    pos, idat, width, height, ctype = 8, b"", 0, 0, 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            width, height, depth, ctype = struct.unpack(">IIBB", body[:10])
            if depth != 8 or ctype not in (2, 6):
                raise ValueError("unsupported PNG (depth %d, colour type %d)" % (depth, ctype))
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    bpp = 3 if ctype == 2 else 4
    raw = zlib.decompress(idat)
    stride = width * bpp
    prev = bytearray(stride)
    pixels = []
    i = 0
    for _ in range(height):
        f = raw[i]
        line = bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + b) & 255
            elif f == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        pixels.extend(tuple(line[x:x + 3]) for x in range(0, stride, bpp))
        prev = line
    return width, height, pixels


def main():
    chromium, page, workdir = sys.argv[1:4]
    os.makedirs(workdir, exist_ok=True)
    url = "file://" + os.path.abspath(page)
    r = browser(chromium, workdir, "dom", ["--dump-dom"], url + "#romopt-test")
    m = re.search(r'<pre id="romopt-test">(.*?)</pre>', r.stdout, re.S)
    if not m:
        print(json.dumps({"error": "the page wrote no test output", "stderr": r.stderr[-4000:]}))
        return 1
    out = json.loads(html.unescape(m.group(1)))
    console = [l for l in r.stderr.splitlines() if "CONSOLE" in l and ("Uncaught" in l or "Error" in l)
               and "GL Driver Message" not in l]
    t_mid = 0.0
    for mo in out.get("motions", []):
        if mo["poses"]:
            t_mid = max(t_mid, 0.5 * mo["poses"][-1]["t"])
    shot = os.path.join(workdir, "screenshot.png")
    if os.path.exists(shot):
        os.remove(shot)
    r2 = browser(chromium, workdir, "shot", ["--screenshot=" + shot, "--window-size=640,400"],
                 url + "#romopt-test&t=%.6f" % t_mid)
    if not os.path.exists(shot):
        print(json.dumps({"error": "no screenshot", "page": out, "stderr": r2.stderr[-4000:]}))
        return 1
    w, h, px = png_pixels(shot)
    counts = Counter(px)
    common = counts.most_common(1)[0][1]
    print(json.dumps({"page": out, "console": console,
                      "screenshot": {"path": shot, "width": w, "height": h, "distinct_colours": len(counts),
                                     "non_background_fraction": 1.0 - common / float(len(px))}}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
