#!/usr/bin/env python3
"""Writes the robot's visual meshes (Wavefront OBJ, metres, z up) beside this script:

    python3 assets/generate_meshes.py

The URDF's <visual> elements name them by relative path (`../assets/NAME.obj`); the
recording draws them (Rerun Asset3D). Each mesh has the size of the primitive it dresses, so
it sits where the primitive's <collision> twin is: collisions, and the link beams a sweep
stretches, stay primitive. Standard library only; the output is the same on every run.
"""
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))


class Mesh:
    def __init__(self):
        self.v, self.f = [], []

    def vertex(self, x, y, z):
        self.v.append((x, y, z))
        return len(self.v)  # OBJ indices start at 1

    def face(self, *idx):
        self.f.append(idx)

    def prism(self, outline, z0, z1):
        """A closed prism: `outline` (counter-clockwise x, y) from z0 to z1."""
        lo = [self.vertex(x, y, z0) for x, y in outline]
        hi = [self.vertex(x, y, z1) for x, y in outline]
        n = len(outline)
        for i in range(n):
            j = (i + 1) % n
            self.face(lo[i], lo[j], hi[j], hi[i])
        self.face(*reversed(lo))
        self.face(*hi)

    def lathe(self, profile, segments=32, axis_offset=(0.0, 0.0, 0.0)):
        """A solid of revolution about z: `profile` is (radius, z) from bottom to top; the
        ends are closed by fans when their radius is > 0."""
        ox, oy, oz = axis_offset
        rings = []
        for r, z in profile:
            ring = []
            for k in range(segments):
                a = 2 * math.pi * k / segments
                ring.append(self.vertex(ox + r * math.cos(a), oy + r * math.sin(a), oz + z))
            rings.append(ring)
        for lower, upper in zip(rings, rings[1:]):
            for k in range(segments):
                j = (k + 1) % segments
                self.face(lower[k], lower[j], upper[j], upper[k])
        if profile[0][0] > 0:
            c = self.vertex(ox, oy, oz + profile[0][1])
            for k in range(segments):
                self.face(c, rings[0][(k + 1) % segments], rings[0][k])
        if profile[-1][0] > 0:
            c = self.vertex(ox, oy, oz + profile[-1][1])
            for k in range(segments):
                self.face(c, rings[-1][k], rings[-1][(k + 1) % segments])

    def write(self, name, comment):
        path = os.path.join(HERE, name)
        with open(path, "w", newline="\n") as out:
            out.write(f"# {name}: {comment}\n# made by assets/generate_meshes.py\n")
            for x, y, z in self.v:
                out.write(f"v {x:.5f} {y:.5f} {z:.5f}\n")
            for face in self.f:
                out.write("f " + " ".join(str(i) for i in face) + "\n")
        print(f"{path}: {len(self.v)} vertices, {len(self.f)} faces")


def chassis_body():
    """The hull between the tracks: 1.60 × 0.80 × 0.35 m like its collision box (centred),
    with a sloped front and chamfered top edges; a deck plate on top."""
    m = Mesh()
    L, W, H = 1.60, 0.80, 0.35
    c = 0.06  # chamfer
    # Side profile in (x, z), swept along y: sloped nose, chamfered rear.
    xz = [(-L / 2, -H / 2), (L / 2 - 0.12, -H / 2), (L / 2, -H / 2 + 0.14), (L / 2, H / 2 - c),
          (L / 2 - c, H / 2), (-L / 2 + c, H / 2), (-L / 2, H / 2 - c)]
    front = [m.vertex(x, -W / 2, z) for x, z in xz]
    back = [m.vertex(x, W / 2, z) for x, z in xz]
    n = len(xz)
    for i in range(n):
        j = (i + 1) % n
        m.face(front[i], front[j], back[j], back[i])
    m.face(*front)
    m.face(*reversed(back))
    # Deck plate, a little inset, 1 cm proud of the top.
    plate = [(-0.70, -0.32), (0.62, -0.32), (0.62, 0.32), (-0.70, 0.32)]
    m.prism(plate, H / 2 - 0.001, H / 2 + 0.01)
    return m


def turret():
    """The arm's base (link 1): the 0.22 m × 0.20 m drum of its collision cylinder (centred),
    with a chamfered top, and the two cheek plates that carry the shoulder."""
    m = Mesh()
    m.lathe([(0.22, -0.10), (0.22, 0.07), (0.19, 0.10)], segments=48)
    for y in (-0.11, 0.08):
        m.prism([(-0.10, y), (0.10, y), (0.10, y + 0.03), (-0.10, y + 0.03)], 0.10, 0.20)
    return m


def extinguisher():
    """The extinguisher on the deck: a 6 kg powder cylinder (Ø 0.18 m, 0.50 m to the
    shoulder) with a domed top, its valve head and hose stub; origin at the base."""
    m = Mesh()
    r = 0.09
    profile = [(r * 0.96, 0.0), (r, 0.01), (r, 0.50)]
    for k in range(1, 7):
        a = math.pi / 2 * k / 6
        profile.append((r * math.cos(a) + 1e-3 * (k == 6), 0.50 + 0.06 * math.sin(a)))
    m.lathe(profile, segments=32)
    m.lathe([(0.022, 0.555), (0.022, 0.62), (0.03, 0.63), (0.03, 0.66)], segments=16)
    m.prism([(-0.01, -0.01), (0.12, -0.01), (0.12, 0.01), (-0.01, 0.01)], 0.63, 0.65)
    return m


def nozzle():
    """The spray nozzle: 0.15 m along z like its cylinder (centred), a Ø 0.06 m body that
    flares into a horn at the +z end (the spray point P)."""
    m = Mesh()
    m.lathe([(0.03, -0.075), (0.03, 0.02), (0.024, 0.035), (0.034, 0.065), (0.042, 0.075)],
            segments=24)
    return m


if __name__ == "__main__":
    chassis_body().write("chassis_body.obj", "the chassis hull, centred, 1.60 x 0.80 x 0.35 m")
    turret().write("turret.obj", "link 1 (turret), centred drum r 0.22 m h 0.20 m, cheek plates")
    extinguisher().write("extinguisher.obj", "6 kg extinguisher, origin at its base")
    nozzle().write("nozzle.obj", "the nozzle, centred, 0.15 m along z, horn at +z")
