#!/usr/bin/env python3
"""png_check.py FILE... — exits 0 when every file is a PNG of 8-bit RGB/RGBA
whose pixels are not all one colour (what sgview and the examples write);
prints why otherwise.  Standard library only."""
import struct, sys, zlib

def pixels(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    pos, idat, hdr = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            hdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    w, h, depth, ctype, _, _, interlace = hdr
    if depth != 8 or ctype not in (2, 6) or interlace:
        raise ValueError(f"unexpected format depth {depth} colour type {ctype}")
    bpp = 4 if ctype == 6 else 3
    raw, stride, prev, rows = zlib.decompress(idat), w * bpp, bytearray(w * bpp), []
    for y in range(h):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c; pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line)); prev = line
    return w, h, bpp, rows

bad = 0
for path in sys.argv[1:]:
    try:
        w, h, bpp, rows = pixels(path)
        colours = {r[i:i + bpp] for r in rows[::max(1, h // 32)] for i in range(0, len(r), bpp)}
        if w < 1 or h < 1 or len(colours) < 2:
            raise ValueError(f"{w}x{h}, {len(colours)} colour(s): uniform")
    except Exception as e:  # any malformed file is a failure, with its reason
        print(f"{path}: {e}"); bad = 1
sys.exit(bad)
