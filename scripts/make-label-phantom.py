#!/usr/bin/python3
"""Writes tests/data/volumes/liver_labels.nrrd: a liver-like label map made from analytic shapes
(no patient data), for the label-map reconstruction (issue 15). 112 x 96 x 80 voxels of
1.0 x 1.0 x 1.5 mm, uint8, gzip. Five values: 0 background, 1 liver (a two-lobed, deformed
ellipsoid with a bumpy surface), 2 portal/hepatic vessels (tubes that branch inside the liver),
3 a lesion, 4 the gall bladder. Deterministic (no random numbers). Needs python3-numpy."""
import gzip, os, numpy as np
nx, ny, nz = 112, 96, 80
sp = np.array([1.0, 1.0, 1.5])
i, j, k = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing='ij')
x, y, z = i * sp[0], j * sp[1], k * sp[2]          # mm, voxel centres
lab = np.zeros((nx, ny, nz), np.uint8)
# body: an elliptic cylinder along z
body = ((x - 56) / 54) ** 2 + ((y - 48) / 44) ** 2 < 1
# liver: right lobe (large) + left lobe (smaller), smoothly joined, with a bumpy surface
def ell(cx, cy, cz, rx, ry, rz):
    return ((x - cx) / rx) ** 2 + ((y - cy) / ry) ** 2 + ((z - cz) / rz) ** 2
bump = 0.06 * np.sin(x / 7.0) * np.cos(y / 9.0) + 0.05 * np.sin(z / 8.0 + x / 11.0)
right = ell(40, 46, 60, 30, 26, 36) + bump
left = ell(72, 40, 66, 22, 14, 22) - 0.5 * bump
liver = (np.minimum(right, left) < 1) & body
lab[liver] = 1
# vessels: a trunk along x with two branches, radius 2.5 .. 1.5 mm, only inside the liver
def tube(p0, p1, r):
    p0, p1 = np.array(p0, float), np.array(p1, float)
    d = p1 - p0; L2 = d @ d
    t = np.clip(((x - p0[0]) * d[0] + (y - p0[1]) * d[1] + (z - p0[2]) * d[2]) / L2, 0, 1)
    return (x - p0[0] - t * d[0]) ** 2 + (y - p0[1] - t * d[1]) ** 2 + (z - p0[2] - t * d[2]) ** 2 < r * r
ves = tube((20, 50, 58), (80, 42, 64), 2.6) | tube((45, 48, 60), (35, 30, 85), 1.8) | tube((60, 45, 62), (70, 60, 90), 1.6)
lab[ves & liver] = 2
# lesion: a sphere in the right lobe
lab[ell(30, 58, 70, 7, 7, 7) < 1] = 3
# gall bladder: a pear under the liver, partly touching it
lab[(ell(52, 68, 44, 8, 6, 11) < 1) & body] = 4
out = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'tests', 'data', 'volumes', 'liver_labels.nrrd')
data = gzip.compress(np.ascontiguousarray(lab.transpose(2, 1, 0)).tobytes(), 9, mtime=0)
hdr = (f"NRRD0004\n# liver-like label map made by scripts/make-label-phantom.py (analytic shapes, no patient data)\n"
       f"type: uint8\ndimension: 3\nsizes: {nx} {ny} {nz}\nspacings: {sp[0]} {sp[1]} {sp[2]}\nencoding: gzip\n\n")
open(out, 'wb').write(hdr.encode() + data)
print(out, {int(v): int((lab == v).sum()) for v in np.unique(lab)})
