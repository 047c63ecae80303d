#!/usr/bin/python3
"""How many vertices a mesh needs to be 10x closer to a smooth surface than flying edges.

Issue 19 asks for a 256^3 export within 2x flying edges' time and at 1/10 of its distance to the
ray-cast surface. With every vertex on the surface, what is left of the distance is the chords'
sagitta: kappa l^2 / 8 for a chord of length l where the normal curvature is kappa. At a uniform
spacing h the mean distance is E = c h^2 mean(kappa) for V ~ A / h^2 vertices; graded spacing
(h^2 ~ kappa^-1/2, the optimum of V at a fixed E) lowers E * V by the factor
J = mean(sqrt(kappa))^2 / mean(kappa) <= 1 (Cauchy-Schwarz), and no spacing does better.

So if our mesh is r times closer than flying edges' at flying edges' vertex count (the bench:
r = 2.2 on Marschner-Lobb, 2.3 on tangle, k = 1), 10x closer needs at least (10 / r) * J times
its vertices. This script measures J on the surfaces themselves: it exports the k = 2 mesh
(polyiso-render), takes the principal curvatures of the analytic field at its vertices (central
differences of the closed form), weights each vertex by a third of its triangles' area, and
prints J for kappa = max(|k1|, |k2|) and for the mean (|k1| + |k2|) / 2, with the vertex factor.

Run from the repository root after building polyiso-render; needs /usr/bin/python3 with numpy.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
from importlib import import_module  # noqa: E402

bench = import_module("bench-mesh-export")


def principal_curvatures(name, p, h=1e-4):
    f = lambda q: bench.field(name, q[:, 0], q[:, 1], q[:, 2])
    e = np.eye(3) * h
    g = np.stack([(f(p + e[a]) - f(p - e[a])) / (2 * h) for a in range(3)], axis=1)
    H = np.zeros((len(p), 3, 3))
    f0 = f(p)
    for a in range(3):
        H[:, a, a] = (f(p + e[a]) - 2 * f0 + f(p - e[a])) / (h * h)
        for b in range(a + 1, 3):
            v = (f(p + e[a] + e[b]) - f(p + e[a] - e[b]) - f(p - e[a] + e[b]) + f(p - e[a] - e[b])) / (4 * h * h)
            H[:, a, b] = H[:, b, a] = v
    gl = np.linalg.norm(g, axis=1)
    n = g / gl[:, None]
    P = np.eye(3)[None] - n[:, :, None] * n[:, None, :]
    S = P @ H @ P / gl[:, None, None]  # the shape operator on the tangent plane (and 0 along n)
    w = np.linalg.eigvalsh(S)
    # Two of the three eigenvalues are the principal curvatures; the third (along n) is ~0.
    idx = np.argsort(np.abs(w), axis=1)
    k = np.take_along_axis(w, idx[:, 1:], axis=1)
    return k[:, 0], k[:, 1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--render", default=os.path.join(ROOT, "build/demo/polyiso-render"))
    ap.add_argument("--ratio", action="append", default=[],
                    help="NAME=R: ours closer than flying edges by R at k = 1 (default: the session 9 bench)")
    args = ap.parse_args()
    ratios = {"marschner-lobb": 2.2, "tangle": 2.3}
    for r in args.ratio:
        k, v = r.split("=")
        ratios[k] = float(v)
    tmp = tempfile.mkdtemp(prefix="polyiso-sagitta-")
    out = {}
    for name in ratios:
        ply = os.path.join(tmp, name + ".ply")
        j = json.loads(subprocess.run([args.render, "analytic:" + name, "--grid", "256", "--export-mesh", ply,
                                       "--mesh-refine", "2", "--json"], check=True, capture_output=True,
                                      text=True).stdout)
        pts, tris = bench.read_ply(ply)
        a = pts[tris[:, 1]] - pts[tris[:, 0]]
        b = pts[tris[:, 2]] - pts[tris[:, 0]]
        area = 0.5 * np.linalg.norm(np.cross(a, b), axis=1)
        wv = np.zeros(len(pts))
        for c in range(3):
            np.add.at(wv, tris[:, c], area / 3)
        k1, k2 = principal_curvatures(name, pts)
        row = {"vertices": int(j["mesh"]["vertices"]), "ratio_k1": ratios[name]}
        for label, kap in (("max", np.maximum(np.abs(k1), np.abs(k2))), ("mean", 0.5 * (np.abs(k1) + np.abs(k2)))):
            m1 = np.sum(wv * kap) / np.sum(wv)
            ms = np.sum(wv * np.sqrt(kap)) / np.sum(wv)
            J = ms * ms / m1
            row[label] = {"J": J, "vertex_factor": 10.0 / ratios[name] * J}
        out[name] = row
        print(f"{name}: J = {row['max']['J']:.3f} (kappa max), {row['mean']['J']:.3f} (kappa mean); "
              f"10x closer than flying edges needs >= {row['max']['vertex_factor']:.2f} / "
              f"{row['mean']['vertex_factor']:.2f} x its vertices")
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
