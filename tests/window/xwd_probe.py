#!/usr/bin/env python3
"""xwd_probe.py — reads an X window dump (xwd -root) and reports on its pixels.

  xwd_probe.py FILE stats X Y W H      fraction of the box's pixels that are
                                       background (near black), red-dominant
                                       and cyan-dominant, foreground (away from
                                       the box's most common colour), and the
                                       mean colour
  xwd_probe.py FILE diff FILE2 X Y W H fraction of the box's pixels that differ

Plain Python on purpose: the window test needs no image library.
"""
import struct
import sys


def load(path):
    with open(path, "rb") as f:
        data = f.read()
    hdr = struct.unpack(">25I", data[:100])
    header_size, version, fmt, depth, width, height = hdr[:6]
    byte_order, bpp, bpl = hdr[7], hdr[11], hdr[12]
    rmask, gmask, bmask, ncolors = hdr[14], hdr[15], hdr[16], hdr[19]
    if version != 7 or fmt != 2 or bpp != 32:
        sys.exit(f"xwd_probe: unsupported dump (version {version}, format {fmt}, {bpp} bpp)")
    off = header_size + 12 * ncolors
    shift = lambda m: (m & -m).bit_length() - 1
    rs, gs, bs = shift(rmask), shift(gmask), shift(bmask)
    end = "<" if byte_order == 0 else ">"

    def px(x, y):
        (v,) = struct.unpack_from(end + "I", data, off + y * bpl + 4 * x)
        return (v >> rs) & 255, (v >> gs) & 255, (v >> bs) & 255

    return width, height, px


def box(args, w, h):
    x, y, bw, bh = (int(a) for a in args)
    return range(max(0, y), min(h, y + bh)), range(max(0, x), min(w, x + bw))


def main():
    path, cmd = sys.argv[1], sys.argv[2]
    w, h, px = load(path)
    if cmd == "stats":
        ys, xs = box(sys.argv[3:7], w, h)
        n = bg = red = cyan = fg = 0
        tot = [0, 0, 0]
        count = {}
        for y in ys:
            for x in xs:
                c = px(x, y)
                count[c] = count.get(c, 0) + 1
        common = max(count, key=count.get) if count else (0, 0, 0)
        for y in ys:
            for x in xs:
                r, g, b = px(x, y)
                fg += max(abs(r - common[0]), abs(g - common[1]), abs(b - common[2])) > 8
                n += 1
                tot[0] += r; tot[1] += g; tot[2] += b
                if r + g + b < 24:
                    bg += 1
                elif r > 2 * max(g, b) + 16:
                    red += 1
                elif min(g, b) > 2 * r + 16:
                    cyan += 1
        n = max(n, 1)
        print(f"pixels {n} background {bg / n:.4f} red {red / n:.4f} cyan {cyan / n:.4f} "
              f"fg {fg / n:.4f} mean {tot[0] / n:.1f} {tot[1] / n:.1f} {tot[2] / n:.1f}")
    elif cmd == "diff":
        w2, h2, px2 = load(sys.argv[3])
        ys, xs = box(sys.argv[4:8], min(w, w2), min(h, h2))
        n = d = 0
        for y in ys:
            for x in xs:
                n += 1
                d += px(x, y) != px2(x, y)
        print(f"pixels {n} differ {d / max(n, 1):.4f}")
    else:
        sys.exit(f"xwd_probe: unknown command {cmd}")


if __name__ == "__main__":
    main()
