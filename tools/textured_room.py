#!/usr/bin/env python3
"""Writes a textured glTF room (a floor, four walls, a ceiling and a picture, each with its own
PNG texture and an mpcat40 material name) for looking at sasra's textured rendering:

    python3 tools/textured_room.py /tmp/room
    sasra render /tmp/room/room.gltf --position 0,0,1.5 --rotation 0,0.2588,0,0.9659 --out /tmp/room/frame

Standard library only (PNG through zlib). The textures are procedural: floor boards, bricks,
a plaster ceiling, and a picture of stripes, so that aliasing and mip levels show.
"""

import json
import math
import struct
import sys
import zlib
from pathlib import Path


def png(path, w, h, pixel):
    rows = b"".join(
        b"\x00" + bytes(c for x in range(w) for c in pixel(x, y)) for y in range(h)
    )

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    ihdr = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)
    path.write_bytes(
        b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b"")
    )


def boards(x, y):
    board = (y // 32) % 2
    grain = int(12 * math.sin(x * 0.09 + 3 * board) + 8 * math.sin(y * 0.5))
    seam = 40 if y % 32 == 0 or (x + 64 * board) % 256 == 0 else 0
    return (max(0, 150 + grain - seam), max(0, 100 + grain - seam), max(0, 60 + grain // 2 - seam))


def bricks(x, y):
    row = y // 16
    mortar = y % 16 == 0 or (x + 16 * (row % 2)) % 32 == 0
    if mortar:
        return (200, 195, 185)
    shade = ((x // 32) * 37 + row * 61) % 40
    return (150 + shade, 70 + shade // 2, 50)


def plaster(x, y):
    v = 235 + int(6 * math.sin(x * 0.7) * math.sin(y * 0.9))
    return (v, v, v - 4)


def stripes(x, y):
    return (30, 60, 160) if (x // 4) % 2 == 0 else (240, 200, 40)


def main():
    out = Path(sys.argv[1] if len(sys.argv) > 1 else "room")
    out.mkdir(parents=True, exist_ok=True)
    png(out / "boards.png", 256, 256, boards)
    png(out / "bricks.png", 128, 128, bricks)
    png(out / "plaster.png", 64, 64, plaster)
    png(out / "stripes.png", 64, 64, stripes)
    # Quads: (material, texture, corners counter-clockwise seen from inside, uv repeat).
    W, D, H = 3.0, 4.0, 2.8
    quads = [
        ("2_floor", 0, [(-W, 0, D), (W, 0, D), (W, 0, -D), (-W, 0, -D)], (3, 4)),
        ("17_ceiling", 2, [(-W, H, -D), (W, H, -D), (W, H, D), (-W, H, D)], (6, 8)),
        ("1_wall", 1, [(-W, 0, -D), (W, 0, -D), (W, H, -D), (-W, H, -D)], (4, 2)),
        ("1_wall", 1, [(W, 0, D), (-W, 0, D), (-W, H, D), (W, H, D)], (4, 2)),
        ("1_wall", 1, [(-W, 0, D), (-W, 0, -D), (-W, H, -D), (-W, H, D)], (5, 2)),
        ("1_wall", 1, [(W, 0, -D), (W, 0, D), (W, H, D), (W, H, -D)], (5, 2)),
        ("6_picture", 3, [(-1.0, 1.0, -D + 0.02), (1.0, 1.0, -D + 0.02), (1.0, 2.2, -D + 0.02), (-1.0, 2.2, -D + 0.02)], (1, 1)),
    ]
    blob = bytearray()
    views, accessors, prims, materials = [], [], [], []
    for name, tex, corners, (ru, rv) in quads:
        pos = [c for p in corners for c in p]
        uv = [0, rv, ru, rv, ru, 0, 0, 0]
        idx = [0, 1, 2, 0, 2, 3]
        for data, fmt, comp, count, kind in [(pos, "f", 5126, 4, "VEC3"), (uv, "f", 5126, 4, "VEC2"), (idx, "H", 5123, 6, "SCALAR")]:
            while len(blob) % 4:
                blob.append(0)
            start = len(blob)
            blob += struct.pack("<%d%s" % (len(data), fmt), *data)
            views.append({"buffer": 0, "byteOffset": start, "byteLength": len(blob) - start})
            acc = {"bufferView": len(views) - 1, "componentType": comp, "count": count, "type": kind}
            if kind == "VEC3":
                acc["min"] = [min(p[i] for p in corners) for i in range(3)]
                acc["max"] = [max(p[i] for p in corners) for i in range(3)]
            accessors.append(acc)
        a = len(accessors)
        materials.append({"name": name, "doubleSided": True,
                          "pbrMetallicRoughness": {"baseColorTexture": {"index": tex}}})
        prims.append({"attributes": {"POSITION": a - 3, "TEXCOORD_0": a - 2}, "indices": a - 1,
                      "material": len(materials) - 1})
    (out / "room.bin").write_bytes(bytes(blob))
    doc = {
        "asset": {"version": "2.0", "generator": "sasra tools/textured_room.py"},
        "scenes": [{"nodes": [0]}], "scene": 0, "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": prims}],
        "materials": materials,
        "samplers": [{"wrapS": 10497, "wrapT": 10497}],
        "textures": [{"source": i, "sampler": 0} for i in range(4)],
        "images": [{"uri": f} for f in ["boards.png", "bricks.png", "plaster.png", "stripes.png"]],
        "buffers": [{"uri": "room.bin", "byteLength": len(blob)}],
        "bufferViews": views,
        "accessors": accessors,
    }
    (out / "room.gltf").write_text(json.dumps(doc, indent=1))
    print(f"wrote {out / 'room.gltf'}")


if __name__ == "__main__":
    main()
