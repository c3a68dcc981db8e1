#!/usr/bin/env python3
"""Writes model/{cameras,images,points3D}.txt, the COLMAP text model that
tests/io/colmap_test.cc reads (pure Python, no dependencies; deterministic).

Projection as COLMAP does it (src/colmap/sensor/models.h): x_cam = R(q) X + t,
(u, v) = x_cam[:2] / x_cam[2], distortion du, dv, pixel = f (u + du) + c.
POINTS2D are printed with 3 decimals, so every observation is within
0.0005 * sqrt(2) px of the exact projection.

Contents: camera 1 OPENCV (images 1 and 2), camera 2 PINHOLE with fx = fy
(images 5 and 9), camera 7 SIMPLE_RADIAL used by no image. Points 10..15; some
POINTS2D entries have no 3-D point (-1). (Every image observes points:
ReadColmap refuses an image without observations.)
"""
import math
import os

CAMERAS = {
    1: ("OPENCV", 1920, 1080, [1500.0, 1500.0, 960.5, 540.25, -0.081, 0.012, 0.0011, -0.0007]),
    2: ("PINHOLE", 800, 600, [700.0, 700.0, 400.0, 300.0]),
    7: ("SIMPLE_RADIAL", 640, 480, [500.0, 320.0, 240.0, 0.05]),
}
# image id: (camera id, centre, name)
IMAGES = [
    (1, 1, (-3.0, -1.0, -8.0), "left.jpg"),
    (2, 1, (3.0, -0.5, -8.5), "right.jpg"),
    (5, 2, (0.5, -6.0, -6.0), "top.jpg"),
    (9, 2, (0.0, 6.0, -7.0), "far.jpg"),
]
POINTS = {
    10: (-1.2, -0.8, 0.3),
    11: (0.9, -1.1, -0.4),
    12: (1.5, 0.7, 0.2),
    13: (-0.6, 1.3, -0.7),
    14: (0.1, 0.2, 0.9),
    15: (-1.7, 0.4, 0.0),
}
# Per image: POINTS2D entries as point ids, None: a keypoint without 3-D point
# (printed at a fixed pixel).
ENTRIES = {
    1: [10, None, 11, 12, 13, 14],
    2: [11, 10, 12, None, 14, 15],
    5: [None, 13, 14, 15, 10],
    9: [11, None, 12, 13],
}
COLOURS = {10: (255, 0, 0), 11: (0, 255, 0), 12: (0, 0, 255), 13: (128, 128, 128), 14: (10, 20, 30), 15: (1, 2, 3)}


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def normalise(a):
    n = math.sqrt(sum(x * x for x in a))
    return [x / n for x in a]


def look_at(centre):
    """R_cam_from_world whose +z points from `centre` to the origin."""
    z = normalise(sub([0.0, 0.0, 0.0], centre))
    x = normalise(cross(z, [0.0, 0.0, 1.0]))
    y = cross(z, x)
    return [x, y, z]  # rows


def quaternion(R):
    """(w, x, y, z) of a rotation matrix (rows), Shepperd's method."""
    tr = R[0][0] + R[1][1] + R[2][2]
    if tr > 0:
        s = 2.0 * math.sqrt(1.0 + tr)
        q = [0.25 * s, (R[2][1] - R[1][2]) / s, (R[0][2] - R[2][0]) / s, (R[1][0] - R[0][1]) / s]
    elif R[0][0] > R[1][1] and R[0][0] > R[2][2]:
        s = 2.0 * math.sqrt(1.0 + R[0][0] - R[1][1] - R[2][2])
        q = [(R[2][1] - R[1][2]) / s, 0.25 * s, (R[0][1] + R[1][0]) / s, (R[0][2] + R[2][0]) / s]
    elif R[1][1] > R[2][2]:
        s = 2.0 * math.sqrt(1.0 + R[1][1] - R[0][0] - R[2][2])
        q = [(R[0][2] - R[2][0]) / s, (R[0][1] + R[1][0]) / s, 0.25 * s, (R[1][2] + R[2][1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + R[2][2] - R[0][0] - R[1][1])
        q = [(R[1][0] - R[0][1]) / s, (R[0][2] + R[2][0]) / s, (R[1][2] + R[2][1]) / s, 0.25 * s]
    return q


def rotation(q):
    w, x, y, z = q
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]


def project(camera, q, t, X):
    model, _, _, p = camera
    R = rotation(q)
    xc = [sum(R[i][k] * X[k] for k in range(3)) + t[i] for i in range(3)]
    assert xc[2] > 0
    u, v = xc[0] / xc[2], xc[1] / xc[2]
    r2 = u * u + v * v
    if model == "OPENCV":
        fx, fy, cx, cy, k1, k2, p1, p2 = p
        radial = k1 * r2 + k2 * r2 * r2
        du = u * radial + 2 * p1 * u * v + p2 * (r2 + 2 * u * u)
        dv = v * radial + 2 * p2 * u * v + p1 * (r2 + 2 * v * v)
    elif model == "PINHOLE":
        fx, fy, cx, cy = p
        du = dv = 0.0
    else:
        raise ValueError(model)
    return fx * (u + du) + cx, fy * (v + dv) + cy


def main():
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "model")
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, "cameras.txt"), "w") as f:
        f.write("# Camera list with one line of data per camera:\n")
        f.write("#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n")
        f.write("# Number of cameras: %d\n" % len(CAMERAS))
        for cid, (model, w, h, p) in CAMERAS.items():
            f.write("%d %s %d %d %s\n" % (cid, model, w, h, " ".join(repr(x) for x in p)))
    tracks = {pid: [] for pid in POINTS}
    with open(os.path.join(out, "images.txt"), "w") as f:
        f.write("# Image list with two lines of data per image:\n")
        f.write("#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n")
        f.write("#   POINTS2D[] as (X, Y, POINT3D_ID)\n")
        f.write("# Number of images: %d\n" % len(IMAGES))
        for iid, cid, centre, name in IMAGES:
            R = look_at(centre)
            q = quaternion(R)
            q = [round(x, 15) for x in q]
            n = math.sqrt(sum(x * x for x in q))
            q = [x / n for x in q]
            R = rotation(q)
            t = [-sum(R[i][k] * centre[k] for k in range(3)) for i in range(3)]
            f.write("%d %s %s %d %s\n" % (iid, " ".join(repr(x) for x in q), " ".join(repr(x) for x in t), cid, name))
            entries = []
            for idx, pid in enumerate(ENTRIES[iid]):
                if pid is None:
                    entries.append("%.3f %.3f -1" % (12.5 + idx, 33.25 + idx))
                else:
                    u, v = project(CAMERAS[cid], q, t, POINTS[pid])
                    entries.append("%.3f %.3f %d" % (u, v, pid))
                    tracks[pid].append((iid, idx))
            f.write(" ".join(entries) + "\n")
    with open(os.path.join(out, "points3D.txt"), "w") as f:
        f.write("# 3D point list with one line of data per point:\n")
        f.write("#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n")
        f.write("# Number of points: %d\n" % len(POINTS))
        for pid, X in POINTS.items():
            r, g, b = COLOURS[pid]
            track = " ".join("%d %d" % e for e in tracks[pid])
            f.write("%d %s %d %d %d 0.00035 %s\n" % (pid, " ".join(repr(x) for x in X), r, g, b, track))


if __name__ == "__main__":
    main()
