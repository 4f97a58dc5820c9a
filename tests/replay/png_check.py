#!/usr/bin/env python3
"""Checks that a screenshot of the replay page shows a drawn scene, not a blank
canvas: in the middle band of the image (below the info box, above the
timeline) enough pixels differ from the page background and there are enough
distinct colours. Pure Python (zlib only): decodes 8-bit RGB/RGBA PNGs.

usage: png_check.py FILE.png"""
import struct
import sys
import zlib

BACKGROUND = (0xDF, 0xE6, 0xEE)  # viewer/index.html body and scene background


def decode_png(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG file")
    pos, idat, header = 8, [], None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    width, height, depth, colour, _, _, interlace = header
    if depth != 8 or colour not in (2, 6) or interlace != 0:
        raise ValueError(f"{path}: unsupported PNG (depth {depth}, colour type {colour}, interlace {interlace})")
    bpp = 3 if colour == 2 else 4
    raw = zlib.decompress(b"".join(idat))
    stride = width * bpp
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    return width, height, bpp, rows


def main():
    width, height, bpp, rows = decode_png(sys.argv[1])
    top, bottom = int(height * 0.2), int(height * 0.9)
    colours, drawn, total = set(), 0, 0
    for y in range(top, bottom):
        line = rows[y]
        for x in range(width):
            px = tuple(line[x * bpp:x * bpp + 3])
            colours.add(px)
            total += 1
            if max(abs(px[k] - BACKGROUND[k]) for k in range(3)) > 8:
                drawn += 1
    fraction = drawn / total
    print(f"{sys.argv[1]}: {width}x{height}, {len(colours)} colours, {fraction:.1%} of the middle band drawn")
    if len(colours) < 64 or fraction < 0.2:
        print("blank canvas: the scene was not drawn", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
