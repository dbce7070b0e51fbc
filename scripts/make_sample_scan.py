#!/usr/bin/env python3
"""Writes samples/face_sample.wrl: a small face-like range scan in GavabDB's VRML style.

A height field z(x, y) in millimetres (dome, brow, eye sockets, nose, lips, chin) sampled on a
2.0 mm grid inside an ellipse, as quads of an IndexedFaceSet inside a Transform. It stands in for
a real scan until the synthetic scanner exists; rerunning this script gives the same
bytes. Usage: scripts/make_sample_scan.py > samples/face_sample.wrl
"""
import math

PITCH = 2.0
HALF_W, HALF_H = 72.0, 96.0


def g(x, y, cx, cy, sx, sy):
    return math.exp(-(((x - cx) / sx) ** 2 + ((y - cy) / sy) ** 2))


def height(x, y):
    r2 = (x / 80.0) ** 2 + (y / 105.0) ** 2
    z = 60.0 * math.sqrt(max(0.0, 1.0 - r2))                          # head dome
    z += 6.0 * g(x, y, 0, 38, 40, 7)                                  # brow ridge
    z -= 9.0 * (g(x, y, -32, 22, 14, 9) + g(x, y, 32, 22, 14, 9))     # eye sockets
    ridge = max(0.0, 1.0 - abs(y - 5.0) / 32.0)
    z += 22.0 * ridge ** 1.5 * math.exp(-(x / (5.0 + 0.2 * (28 - y))) ** 2)  # nose bridge
    z += 8.0 * g(x, y, 0, -22, 10, 6)                                 # nose tip and alae
    z += 3.0 * g(x, y, 0, -45, 18, 4)                                 # lips
    z -= 2.0 * g(x, y, 0, -52, 16, 2.5)                               # mouth line
    z += 4.0 * g(x, y, 0, -78, 20, 10)                                # chin
    return z


def main():
    nx = int(2 * HALF_W / PITCH) + 1
    ny = int(2 * HALF_H / PITCH) + 1
    index = {}
    points = []
    for j in range(ny):
        y = HALF_H - j * PITCH
        for i in range(nx):
            x = -HALF_W + i * PITCH
            if (x / HALF_W) ** 2 + (y / HALF_H) ** 2 <= 1.0:
                index[(i, j)] = len(points)
                points.append((x, y, height(x, y)))
    quads = []
    for j in range(ny - 1):
        for i in range(nx - 1):
            c = [(i, j), (i, j + 1), (i + 1, j + 1), (i + 1, j)]  # counter-clockwise from +z
            if all(k in index for k in c):
                quads.append([index[k] for k in c])
    print("#VRML V2.0 utf8")
    print("# mpuface sample scan: a procedural face-like range image, 2.0 mm pitch, units mm")
    print("Transform {")
    print("  translation 0 0 -40")
    print("  children [")
    print("    Shape {")
    print("      appearance Appearance { material Material { diffuseColor 0.8 0.7 0.6 } }")
    print("      geometry IndexedFaceSet {")
    print("        solid FALSE")
    print("        coord Coordinate {")
    print("          point [")
    for p in points:
        print("            %.3f %.3f %.3f," % p)
    print("          ]")
    print("        }")
    print("        coordIndex [")
    for q in quads:
        print("          %d, %d, %d, %d, -1," % tuple(q))
    print("        ]")
    print("      }")
    print("    }")
    print("  ]")
    print("}")


if __name__ == "__main__":
    main()
