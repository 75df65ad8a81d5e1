#!/usr/bin/env python3
"""Checks that a demo screenshot shows the scene: the background, the gripper, both boxes
and the goal, each as a patch of its own colour (the colours of adof_viz's sprites).

Usage: check-screenshot.py SHOT.png. Reads 8-bit RGB or RGBA PNGs with the standard
library only (zlib); exits 1 naming every part it does not find."""

import struct
import sys
import zlib

# sRGB colours of adof_viz (src/lib.rs BACKGROUND, src/sprites.rs), times 255.
PARTS = {
    "background": (237, 237, 230),
    "gripper": (64, 64, 77),
    "small box": (217, 115, 26),
    "large box": (153, 89, 38),
    "goal": (26, 166, 64),
}
TOLERANCE = 10
MIN_PIXELS = 40


def pixels(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit(f"{path}: not a PNG")
    at, idat, header = 8, b"", None
    while at < len(data):
        length, kind = struct.unpack(">I4s", data[at : at + 8])
        body = data[at + 8 : at + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        at += 12 + length
    width, height, depth, colour, _, _, interlace = header
    if depth != 8 or colour not in (2, 6) or interlace:
        sys.exit(f"{path}: only 8-bit RGB or RGBA, not interlaced (got {header})")
    size = 3 if colour == 2 else 4
    raw = zlib.decompress(idat)
    stride = width * size
    previous = bytearray(stride)
    for row in range(height):
        start = row * (stride + 1)
        kind, line = raw[start], bytearray(raw[start + 1 : start + 1 + stride])
        for i in range(stride):
            left = line[i - size] if i >= size else 0
            up = previous[i]
            corner = previous[i - size] if i >= size else 0
            if kind == 1:
                line[i] = (line[i] + left) & 255
            elif kind == 2:
                line[i] = (line[i] + up) & 255
            elif kind == 3:
                line[i] = (line[i] + (left + up) // 2) & 255
            elif kind == 4:
                p = left + up - corner
                pa, pb, pc = abs(p - left), abs(p - up), abs(p - corner)
                guess = left if pa <= pb and pa <= pc else up if pb <= pc else corner
                line[i] = (line[i] + guess) & 255
        previous = line
        for x in range(0, stride, size):
            yield tuple(line[x : x + 3])


def main():
    path = sys.argv[1]
    counts = dict.fromkeys(PARTS, 0)
    for pixel in pixels(path):
        for name, colour in PARTS.items():
            if all(abs(a - b) <= TOLERANCE for a, b in zip(pixel, colour)):
                counts[name] += 1
    missing = [name for name, count in counts.items() if count < MIN_PIXELS]
    summary = ", ".join(f"{name} {count}" for name, count in counts.items())
    if missing:
        sys.exit(f"{path}: no {', '.join(missing)} in the picture (pixels: {summary})")
    print(f"{path}: the scene is there (pixels: {summary})")


if __name__ == "__main__":
    main()
