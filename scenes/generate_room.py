#!/usr/bin/env python3
"""Writes the default Sheer scene: scenes/room.obj, scenes/room.mtl and scenes/default.json.

A furnished room with a window in the back wall (z = -0.2, the room extends toward +z), a glass
pane in a wooden frame, a table with a glossy bowl, a chair, a bookshelf, a wall mirror and a rug.
The curtain is simulated (the JSON "curtain" block) and hangs on a rod in front of the window;
a bright point light outside shines through the window and the curtain.

Run from anywhere: python3 scenes/generate_room.py
"""
import json
import math
import os
import re

HERE = os.path.dirname(os.path.abspath(__file__))


class Mesh:
    def __init__(self):
        self.vertices = []
        self.groups = []  # (material, [faces of vertex indices, 1-based])

    def vertex(self, p):
        self.vertices.append(p)
        return len(self.vertices)

    def use(self, material):
        if not self.groups or self.groups[-1][0] != material:
            self.groups.append((material, []))

    def quad(self, a, b, c, d):
        """Two triangles a b c, a c d; the normal follows the right-hand rule."""
        i = [self.vertex(p) for p in (a, b, c, d)]
        self.groups[-1][1].append((i[0], i[1], i[2]))
        self.groups[-1][1].append((i[0], i[2], i[3]))

    def box(self, lo, hi, faces="xXyYzZ"):
        """An axis-aligned box with outward normals; `faces` names the sides to emit."""
        x0, y0, z0 = lo
        x1, y1, z1 = hi
        if "x" in faces:
            self.quad((x0, y0, z0), (x0, y0, z1), (x0, y1, z1), (x0, y1, z0))
        if "X" in faces:
            self.quad((x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1))
        if "y" in faces:
            self.quad((x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1))
        if "Y" in faces:
            self.quad((x0, y1, z0), (x0, y1, z1), (x1, y1, z1), (x1, y1, z0))
        if "z" in faces:
            self.quad((x0, y0, z0), (x0, y1, z0), (x1, y1, z0), (x1, y0, z0))
        if "Z" in faces:
            self.quad((x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1))

    def sphere(self, center, radius, stacks, slices, y_min=-1.0):
        """A UV sphere cut below y_min (in units of the radius), open at the cut."""
        cx, cy, cz = center

        def point(i, j):
            theta = math.pi * i / stacks
            phi = 2 * math.pi * j / slices
            y = math.cos(theta)
            r = math.sin(theta)
            return (cx + radius * r * math.cos(phi), cy + radius * max(y, y_min), cz + radius * r * math.sin(phi))

        for i in range(stacks):
            for j in range(slices):
                a, b = point(i, j), point(i + 1, j)
                c, d = point(i + 1, j + 1), point(i, j + 1)
                if i == 0:
                    ia, ib, ic = self.vertex(a), self.vertex(b), self.vertex(c)
                    self.groups[-1][1].append((ia, ic, ib))
                elif i == stacks - 1:
                    ia, ib, id_ = self.vertex(a), self.vertex(b), self.vertex(d)
                    self.groups[-1][1].append((ia, id_, ib))
                else:
                    self.quad(a, d, c, b)

    def triangle_count(self):
        return sum(len(f) for _, f in self.groups)

    def write(self, path, mtl_name):
        with open(path, "w") as f:
            f.write("# Sheer default room, written by scenes/generate_room.py; do not edit by hand.\n")
            f.write("mtllib %s\n" % mtl_name)
            for v in self.vertices:
                f.write("v %.4f %.4f %.4f\n" % v)
            for material, faces in self.groups:
                f.write("usemtl %s\n" % material)
                for a, b, c in faces:
                    f.write("f %d %d %d\n" % (a, b, c))


# Room: x in [-2.6, 2.6], y in [0, 2.8], z in [-0.2, 5.0]; the back wall holds the window.
X0, X1, Y1, Z0, Z1 = -2.6, 2.6, 2.8, -0.2, 5.0
WALL = 0.2  # back wall thickness (outside face at z = -0.4)
WX0, WX1, WY0, WY1 = -0.8, 0.8, 0.85, 2.2  # window opening

MATERIALS = """# Sheer default room materials (written by scenes/generate_room.py).
newmtl floor
Kd 0.42 0.27 0.16
Ks 0.06 0.06 0.06
sheer_type glossy
sheer_roughness 0.35

newmtl wall
Kd 0.78 0.74 0.66

newmtl ceiling
Kd 0.85 0.85 0.83

newmtl frame
Kd 0.88 0.88 0.86

newmtl glass
Kd 0.96 0.98 0.97
Ni 1.5
sheer_type glass

newmtl sill
Kd 0.7 0.7 0.68

newmtl wood
Kd 0.36 0.2 0.1
Ks 0.1 0.1 0.1
sheer_type glossy
sheer_roughness 0.25

newmtl fabric
Kd 0.22 0.32 0.55

newmtl rug
Kd 0.55 0.14 0.12

newmtl books
Kd 0.2 0.4 0.3

newmtl mirror
Kd 0.9 0.9 0.9
sheer_type mirror

newmtl bowl
Kd 0.05 0.1 0.5
Ks 0.6 0.6 0.6
sheer_type glossy
sheer_roughness 0.1

newmtl rod
Kd 0.15 0.15 0.15
Ks 0.5 0.5 0.5
sheer_type glossy
sheer_roughness 0.2
"""


def build_room():
    m = Mesh()
    # Floor, ceiling and side and front walls, facing into the room
    m.use("floor")
    m.quad((X0, 0, Z0), (X0, 0, Z1), (X1, 0, Z1), (X1, 0, Z0))
    m.use("ceiling")
    m.quad((X0, Y1, Z0), (X1, Y1, Z0), (X1, Y1, Z1), (X0, Y1, Z1))
    m.use("wall")
    m.quad((X0, 0, Z0), (X0, Y1, Z0), (X0, Y1, Z1), (X0, 0, Z1))  # left, normal +x
    m.quad((X1, 0, Z0), (X1, 0, Z1), (X1, Y1, Z1), (X1, Y1, Z0))  # right, normal -x
    m.quad((X0, 0, Z1), (X0, Y1, Z1), (X1, Y1, Z1), (X1, 0, Z1))  # front, normal -z
    # Back wall around the window opening: inside face, outside face, reveals
    zi, zo = Z0, Z0 - WALL
    for z, flip in ((zi, False), (zo, True)):
        panels = [((X0, 0), (X1, WY0)), ((X0, WY1), (X1, Y1)), ((X0, WY0), (WX0, WY1)), ((WX1, WY0), (X1, WY1))]
        for (a0, b0), (a1, b1) in panels:
            q = [(a0, b0, z), (a1, b0, z), (a1, b1, z), (a0, b1, z)]
            m.quad(*(q[::-1] if flip else q))
    m.quad((WX0, WY1, zo), (WX0, WY1, zi), (WX1, WY1, zi), (WX1, WY1, zo))  # reveal top, normal -y
    m.quad((WX0, WY0, zo), (WX0, WY1, zo), (WX0, WY1, zi), (WX0, WY0, zi))  # reveal left, normal +x
    m.quad((WX1, WY0, zo), (WX1, WY0, zi), (WX1, WY1, zi), (WX1, WY1, zo))  # reveal right, normal -x
    m.use("sill")
    m.box((WX0 - 0.08, WY0 - 0.04, zo), (WX1 + 0.08, WY0, zi + 0.08), "xXYzZ")
    # Window frame and mullions, glass pane (a thin slab so refraction enters and leaves)
    m.use("frame")
    zf0, zf1 = -0.33, -0.27
    t = 0.05
    m.box((WX0, WY0, zf0), (WX1, WY0 + t, zf1), "YzZ")
    m.box((WX0, WY1 - t, zf0), (WX1, WY1, zf1), "yzZ")
    m.box((WX0, WY0 + t, zf0), (WX0 + t, WY1 - t, zf1), "XzZ")
    m.box((WX1 - t, WY0 + t, zf0), (WX1, WY1 - t, zf1), "xzZ")
    m.box((-0.02, WY0 + t, zf0), (0.02, WY1 - t, zf1), "xXzZ")
    m.box((WX0 + t, 1.5, zf0), (-0.02, 1.54, zf1), "yYzZ")
    m.box((0.02, 1.5, zf0), (WX1 - t, 1.54, zf1), "yYzZ")
    m.use("glass")
    m.box((WX0 + t, WY0 + t, -0.305), (WX1 - t, WY1 - t, -0.295), "zZ")
    # Curtain rod with brackets
    m.use("rod")
    m.box((-1.3, 2.46, -0.17), (1.3, 2.5, -0.13), "yYzZxX")
    m.box((-1.25, 2.47, Z0), (-1.22, 2.49, -0.17), "xXyY")
    m.box((1.22, 2.47, Z0), (1.25, 2.49, -0.17), "xXyY")
    # Rug
    m.use("rug")
    m.box((-1.4, 0.0, 1.6), (1.2, 0.01, 3.6), "Y")
    # Table: top and four legs, at the right of the window
    m.use("wood")
    tx0, tx1, tz0, tz1, th = 0.9, 2.1, 1.4, 2.3, 0.74
    m.box((tx0, th - 0.04, tz0), (tx1, th, tz1))
    for lx, lz in ((tx0 + 0.05, tz0 + 0.05), (tx1 - 0.1, tz0 + 0.05), (tx0 + 0.05, tz1 - 0.1), (tx1 - 0.1, tz1 - 0.1)):
        m.box((lx, 0, lz), (lx + 0.05, th - 0.04, lz + 0.05), "xXzZ")
    # Chair: seat, back, four legs, facing the table
    m.use("fabric")
    cx0, cx1, cz0, cz1, sh = 1.25, 1.7, 2.45, 2.9, 0.45
    m.box((cx0, sh - 0.05, cz0), (cx1, sh, cz1))
    m.box((cx0, sh, cz1 - 0.05), (cx1, 1.0, cz1))
    m.use("wood")
    for lx, lz in ((cx0, cz0), (cx1 - 0.04, cz0), (cx0, cz1 - 0.04), (cx1 - 0.04, cz1 - 0.04)):
        m.box((lx, 0, lz), (lx + 0.04, sh - 0.05, lz + 0.04), "xXzZ")
    # Bookshelf on the left wall: sides, shelves, books
    sx0, sx1, sz0, sz1, sh_top = X0, X0 + 0.35, 1.2, 2.3, 1.9
    m.box((sx0, 0, sz0), (sx1, sh_top, sz0 + 0.03), "XyYzZ")
    m.box((sx0, 0, sz1 - 0.03), (sx1, sh_top, sz1), "XyYzZ")
    for k in range(5):
        y = 0.05 + k * 0.45
        m.box((sx0, y, sz0 + 0.03), (sx1, y + 0.03, sz1 - 0.03), "XyY")
    m.use("books")
    for k in range(4):
        y = 0.08 + k * 0.45
        m.box((sx0 + 0.03, y, sz0 + 0.08 + 0.1 * k), (sx1 - 0.04, y + 0.3, sz0 + 0.5 + 0.1 * k), "XYzZ")
    # Mirror on the right wall, in a frame
    m.use("wood")
    m.box((X1 - 0.03, 1.05, 1.3), (X1, 2.15, 2.4), "xyYzZ")
    m.use("mirror")
    m.quad((X1 - 0.031, 1.1, 1.35), (X1 - 0.031, 1.1, 2.35), (X1 - 0.031, 2.1, 2.35), (X1 - 0.031, 2.1, 1.35))
    # Glossy bowl on the table
    m.use("bowl")
    m.sphere((1.45, th + 0.12, 1.85), 0.14, 6, 10, y_min=-0.85)
    return m


def main():
    room = build_room()
    room.write(os.path.join(HERE, "room.obj"), "room.mtl")
    with open(os.path.join(HERE, "room.mtl"), "w") as f:
        f.write(MATERIALS)
    columns, rows = 100, 64
    curtain_triangles = 2 * (columns - 1) * (rows - 1)
    scene = {
        "obj": "room.obj",
        "camera": {"position": [0.2, 1.45, 4.3], "target": [-0.15, 1.25, 0.0], "up": [0, 1, 0], "fov": 62},
        "lights": [{"position": [0.6, 2.9, -3.5], "intensity": [260, 235, 200]},
                   {"position": [-1.0, 2.6, 4.2], "intensity": [2.5, 2.3, 2.0]}],
        "ambient": [0.035, 0.04, 0.05],
        "materials": {
            "voile": {"type": "woven", "color": [0.97, 0.95, 0.9], "roughness": 0.45, "ior": 1.5,
                      "warp_cover": 0.45, "weft_cover": 0.45, "thickness_ratio": 0.6, "tb0": 0.55,
                      "t_ms": 0.5, "k_a": 0.3}
        },
        "curtain": {"columns": columns, "rows": rows, "width": 2.2, "height": 2.15, "rod_start": [-1.1, 2.44, -0.15],
                    "material": "voile", "mass": 0.1, "stretch_compliance": 1e-8, "bend_compliance": 1e-4,
                    "damping": 0.02, "substeps": 20, "sliding_rings": False, "tethers": True},
        "colliders": [
            {"type": "box", "min": [-2.6, -1.0, -0.4], "max": [2.6, 0.0, 5.0]},
            {"type": "box", "min": [0.9, 0.0, 1.4], "max": [2.1, 0.74, 2.3]},
        ],
        "wind": {"direction": [0, 0, 1], "speed": 0.7, "gust_strength": 0.6, "gust_period": 2.5},
        "animation": {"fps": 30, "frames": 150},
        "render": {"width": 320, "height": 320, "trace_depth": 4},
    }
    text = json.dumps(scene, indent=2)
    # Keep number lists on one line
    text = re.sub(r"\[\s+([^\[\]{}]*?)\s+\]", lambda m: "[" + ", ".join(v.strip() for v in m.group(1).split(",")) + "]", text)
    with open(os.path.join(HERE, "default.json"), "w") as f:
        f.write(text + "\n")
    print("room: %d triangles, curtain: %d, total %d" % (room.triangle_count(), curtain_triangles,
                                                            room.triangle_count() + curtain_triangles))


if __name__ == "__main__":
    main()
