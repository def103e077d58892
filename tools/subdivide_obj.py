#!/usr/bin/env python3
"""Split every triangle of an OBJ written by `sasra scene export` into 4**k smaller ones.

Dev tooling for the large-mesh render benchmark (docs/results.md): the geometry and the
per-face labels stay the same, only the triangle count grows.

    python3 tools/subdivide_obj.py house.obj big.obj 4    # 6,750 -> 1,728,000 triangles
"""
import sys


def split(tri, k):
    if k == 0:
        return [tri]
    a, b, c = tri
    mid = lambda p, q: tuple((x + y) / 2 for x, y in zip(p, q))
    ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
    out = []
    for t in ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)):
        out.extend(split(t, k - 1))
    return out


def main(src, dst, k):
    verts, out, count = [], [], 0
    for line in open(src):
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            verts.append(tuple(float(x) for x in parts[1:4]))
        elif parts[0] == "f":
            idx = [int(p.split("/")[0]) - 1 for p in parts[1:]]
            for tri in split(tuple(verts[i] for i in idx), k):
                for v in tri:
                    out.append("v %.6f %.6f %.6f\n" % v)
                out.append("f -3 -2 -1\n")
                count += 1
        elif parts[0] in ("g", "usemtl", "o"):
            out.append(line)
    with open(dst, "w") as f:
        f.writelines(out)
    print(f"{count} triangles -> {dst}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]))
