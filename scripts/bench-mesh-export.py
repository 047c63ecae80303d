#!/usr/bin/python3
"""Mesh export (issue 19) against VTK's flying edges on the same grid samples.

For each dataset: polyiso-render --export-mesh (the mesh on the spline; its own mesh_ms, best of
--repeats runs) and vtkFlyingEdges3D on the samples the spline interpolates (the cell centres of
the same grid, normals on; best of --repeats first Update() calls in fresh processes, as our
exports run, and best of --repeats in-process calls after an untimed one). Both meshes are then compared with
the ray-cast surface: the CPU reference tracer's --ortho depth (polyiso-render --reference
--depth) against the first hit of the same rays on each mesh (vtkOBBTree), in cells; for the
analytic sphere and torus also every vertex's distance to the true surface.

Run from the repository root after building polyiso-render; needs /usr/bin/python3 with vtk
(python3-vtk9) and numpy. Writes docs/bench/mesh-export.json and prints the table of
docs/bench/mesh-export.md.
"""
import argparse
import json
import math
import os
import struct
import subprocess
import sys
import tempfile
import time

import numpy as np
import vtk
from vtk.util import numpy_support

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def field(name, x, y, z):
    if name == "sphere":
        return x * x + y * y + z * z
    if name == "torus":
        q = np.sqrt(x * x + y * y) - 0.6
        return q * q + z * z
    if name == "tangle":
        t = lambda v: v ** 4 - 5 * v * v
        return t(x) + t(y) + t(z) + 11.8
    if name == "marschner-lobb":
        r = np.sqrt(x * x + y * y)
        rho = np.cos(2 * math.pi * 6.0 * np.cos(math.pi * r / 2))
        return (1 - np.sin(math.pi * z / 2) + 0.25 * (1 + rho)) / (2 * 1.25)
    if name == "hydrogen":
        r = np.sqrt(x * x + y * y + z * z)
        v = (2 * z * z - x * x - y * y) * np.exp(-r / 3) / (72 * math.exp(-2))
        return v * v
    if name == "thin-shell":
        q = np.sqrt(x * x + y * y + z * z) - 0.6
        return q * q
    raise ValueError(name)


def true_distance(name, p):
    if name == "sphere":
        return np.abs(np.linalg.norm(p, axis=1) - 0.6)
    if name == "torus":
        return np.abs(np.hypot(np.hypot(p[:, 0], p[:, 1]) - 0.6, p[:, 2]) - 0.25)
    return None


def read_pfm(path):
    with open(path, "rb") as f:
        assert f.readline().strip() == b"Pf"
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        data = np.frombuffer(f.read(), dtype="<f4" if scale < 0 else ">f4").reshape(h, w)
    return data[::-1]  # PFM rows are bottom-up; row 0 = top


def read_ply(path):
    with open(path, "rb") as f:
        nv = nf = 0
        while True:
            line = f.readline()
            if line.startswith(b"element vertex"):
                nv = int(line.split()[2])
            elif line.startswith(b"element face"):
                nf = int(line.split()[2])
            elif line.startswith(b"end_header"):
                break
        verts = np.frombuffer(f.read(nv * 24), dtype="<f4").reshape(nv, 6)
        faces = np.frombuffer(f.read(nf * 13), dtype=np.uint8).reshape(nf, 13)
        tri = faces[:, 1:].copy().view("<u4").reshape(nf, 3)
    return verts[:, :3].astype(np.float64), tri


COLD_FE = r"""
import sys, time, numpy as np, vtk
from vtk.util import numpy_support
def image(a, origin, spacing):
    img = vtk.vtkImageData()
    img.SetDimensions(a.shape[2], a.shape[1], a.shape[0])
    img.SetOrigin(*origin)
    img.SetSpacing(*spacing)
    img.GetPointData().SetScalars(numpy_support.numpy_to_vtk(a.ravel(), deep=True))
    return img
def fe(img, iso):
    f = vtk.vtkFlyingEdges3D()
    f.SetInputData(img)
    f.SetValue(0, iso)
    f.ComputeNormalsOn()
    return f
a = np.load(sys.argv[1])
iso = float(sys.argv[2])
origin = [float(v) for v in sys.argv[3:6]]
spacing = [float(v) for v in sys.argv[6:9]]
small = fe(image(np.ascontiguousarray(a[::16, ::16, ::16]), origin, spacing), iso)
small.Update()  # loads the code and starts the thread pool, on 1/4096 of the samples
f = fe(image(a, origin, spacing), iso)
t0 = time.perf_counter()
f.Update()
print((time.perf_counter() - t0) * 1e3)
"""


def cold_flying_edges(samples, iso, origin, spacing, repeats, tmp):
    """Flying edges' first Update() in a fresh process, as our export runs: its output arrays on
    fresh pages. In one process the later calls reuse the freed memory and skip those page
    faults (on these VMs 4-5x faster: 22 against 110 ms on Marschner-Lobb), which our
    polyiso-render timings never get."""
    path = os.path.join(tmp, "samples.npy")
    np.save(path, samples)
    args = [sys.executable, "-c", COLD_FE, path, repr(float(iso))] + [repr(float(v)) for v in origin] + \
        [repr(float(v)) for v in spacing]
    return [float(subprocess.run(args, check=True, capture_output=True, text=True).stdout.strip().splitlines()[-1])
            for _ in range(repeats)]


def polydata(points, tris):
    pd = vtk.vtkPolyData()
    pts = vtk.vtkPoints()
    pts.SetData(numpy_support.numpy_to_vtk(np.ascontiguousarray(points), deep=True))
    pd.SetPoints(pts)
    cells = np.hstack([np.full((len(tris), 1), 3, dtype=np.int64), tris.astype(np.int64)]).ravel()
    ca = vtk.vtkCellArray()
    ca.SetCells(len(tris), numpy_support.numpy_to_vtkIdTypeArray(cells, deep=True))
    pd.SetPolys(ca)
    return pd


def ray_depths(pd, lo, hi, w, h):
    """First hit along -z of the --ortho rays (depth from the max-z face), +inf where none."""
    tree = vtk.vtkOBBTree()
    tree.SetDataSet(pd)
    tree.BuildLocator()
    pts = vtk.vtkPoints()
    out = np.full((h, w), np.inf)
    ext = hi - lo
    top, bottom = hi[2] + 1e-3 * ext[2], lo[2] - 1e-3 * ext[2]
    for j in range(h):
        y = hi[1] - (j + 0.5) / h * ext[1]
        for i in range(w):
            x = lo[0] + (i + 0.5) / w * ext[0]
            if tree.IntersectWithLine((x, y, top), (x, y, bottom), pts, None) and pts.GetNumberOfPoints():
                zs = [pts.GetPoint(k)[2] for k in range(pts.GetNumberOfPoints())]
                out[j, i] = hi[2] - max(zs)
    return out


def closest_distances(pd, ref, lo, hi, w, h, cell):
    """Distance from each ray-cast hit point (on the spline's isosurface) to the nearest point of
    the mesh, in cells: unlike the depth along the ray, a grazing ray does not magnify it."""
    loc = vtk.vtkStaticCellLocator()
    loc.SetDataSet(pd)
    loc.BuildLocator()
    ext = hi - lo
    js, is_ = np.nonzero(np.isfinite(ref))
    cp = [0.0, 0.0, 0.0]
    cid, sid, d2 = vtk.reference(0), vtk.reference(0), vtk.reference(0.0)
    out = np.empty(len(js))
    for n, (j, i) in enumerate(zip(js, is_)):
        p = (lo[0] + (i + 0.5) / w * ext[0], hi[1] - (j + 0.5) / h * ext[1], hi[2] - ref[j, i])
        loc.FindClosestPoint(p, cp, cid, sid, d2)
        out[n] = math.sqrt(float(d2))
    d = out / cell
    return {"points": int(d.size), "mean_cells": float(d.mean()) if d.size else None,
            "p99_cells": float(np.percentile(d, 99)) if d.size else None, "max_cells": float(d.max()) if d.size else None}


def compare(depth, ref, cell):
    both = np.isfinite(depth) & np.isfinite(ref)
    d = np.abs(depth[both] - ref[both]) / cell
    return {
        "pixels_both": int(both.sum()),
        "missing": int((np.isfinite(ref) & ~np.isfinite(depth)).sum()),
        "extra": int((~np.isfinite(ref) & np.isfinite(depth)).sum()),
        "mean_cells": float(d.mean()) if d.size else None,
        "p99_cells": float(np.percentile(d, 99)) if d.size else None,
        "max_cells": float(d.max()) if d.size else None,
    }


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("failed: " + " ".join(cmd) + "\n" + r.stderr)
    return r.stdout


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--render", default=os.path.join(ROOT, "build/demo/polyiso-render"))
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--size", type=int, default=192, help="ortho rays per axis for the distances")
    ap.add_argument("--quick", action="store_true", help="small datasets only")
    ap.add_argument("--large-only", action="store_true", help="the 256^3 volumes and ch2bet only")
    ap.add_argument("--refined-only", action="store_true", help="only the rows at a fixed --mesh-refine")
    ap.add_argument("--chords-only", action="store_true", help="only the rows with a --mesh-tolerance")
    ap.add_argument("--times-only", action="store_true",
                    help="times and vertex counts only, no ray distances (they depend on the mesh alone)")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs/bench/mesh-export"))
    args = ap.parse_args()

    # (input, grid N or 0 for the file's own, iso or None for the default, --mesh-refine or 0 for
    # automatic, --mesh-tolerance or None). The refine-2 rows show what a finer lattice buys
    # against flying edges at its one resolution: the chords between vertices on the surface
    # dominate the distance otherwise; the tolerance rows what chord refinement buys instead (new
    # vertices only where the chords stray).
    datasets = [("analytic:sphere", 48, None, 0, None), ("analytic:torus", 64, None, 0, None), ("analytic:hydrogen", 64, None, 0, None),
                ("analytic:thin-shell", 64, None, 0, None)]
    if args.large_only:
        datasets = []
    if not args.quick:
        ch2bet = os.path.join(ROOT, "tests/data/volumes/ch2bet.nii.gz")
        datasets += [("analytic:marschner-lobb", 256, None, 0, None), ("analytic:marschner-lobb", 256, None, 2, None),
                     ("analytic:marschner-lobb", 256, None, 1, "0.06cells"), ("analytic:marschner-lobb", 256, None, 1, "0.04cells"),
                     ("analytic:tangle", 256, None, 0, None), ("analytic:tangle", 256, None, 2, None),
                     ("analytic:tangle", 256, None, 1, "0.003cells"),
                     (ch2bet, 0, 46.0, 0, None), (ch2bet, 0, 46.0, 2, None), (ch2bet, 0, 46.0, 1, "0.1cells")]
    if args.refined_only:
        datasets = [d for d in datasets if d[3] and not d[4]]
    if args.chords_only:
        datasets = [d for d in datasets if d[4]]
    rows = []
    tmp = tempfile.mkdtemp(prefix="polyiso-mesh-bench-")
    for inp, n, iso, refine, tolerance in datasets:
        common = [inp] + (["--grid", str(n)] if n else []) + (["--iso", str(iso)] if iso is not None else [])
        ply = os.path.join(tmp, "m.ply")
        export = ["--export-mesh", ply, "--json"] + (["--mesh-refine", str(refine)] if refine else []) + \
            (["--mesh-tolerance", tolerance] if tolerance else [])
        runs = [json.loads(run([args.render] + common + export)) for _ in range(args.repeats)]
        best = min(runs, key=lambda j: j["mesh"]["mesh_ms"])
        m = best["mesh"]
        lo, hi = np.array(best["domain"]["lo"]), np.array(best["domain"]["hi"])
        dims = np.array(best["grid"])
        iso_v = m["isovalue"]
        h = (hi - lo) / dims
        # The samples the spline interpolates: cell centres (analytic) or the voxels (a volume at
        # its native grid, read by VTK with polyiso's geometry).
        if inp.startswith("analytic:"):
            name = inp.split(":", 1)[1]
            ax = [lo[a] + (np.arange(dims[a]) + 0.5) * h[a] for a in range(3)]
            Z, Y, X = np.meshgrid(ax[2], ax[1], ax[0], indexing="ij")
            samples = field(name, X, Y, Z).astype(np.float32)
        else:
            name = None
            reader = vtk.vtkNIFTIImageReader()
            reader.SetFileName(inp)
            reader.Update()
            arr = numpy_support.vtk_to_numpy(reader.GetOutput().GetPointData().GetScalars())
            samples = arr.astype(np.float32).reshape(dims[2], dims[1], dims[0])
        img = vtk.vtkImageData()
        img.SetDimensions(*[int(d) for d in dims])
        img.SetOrigin(*(lo + 0.5 * h))
        img.SetSpacing(*h)
        img.GetPointData().SetScalars(numpy_support.numpy_to_vtk(samples.ravel(), deep=True))
        fe = vtk.vtkFlyingEdges3D()
        fe.SetInputData(img)
        fe.SetValue(0, iso_v)
        fe.ComputeNormalsOn()
        fe_ms = []
        # One untimed run first: in a fresh process the first rows' Update() calls took 5x the
        # later ones on the same samples (108 against 22 ms on Marschner-Lobb).
        fe.Update()
        for _ in range(args.repeats):
            fe.Modified()
            t0 = time.perf_counter()
            fe.Update()
            fe_ms.append((time.perf_counter() - t0) * 1e3)
        fe_cold = cold_flying_edges(samples, iso_v, lo + 0.5 * h, h, args.repeats, tmp)
        fe_out = fe.GetOutput()
        fe_pts = numpy_support.vtk_to_numpy(fe_out.GetPoints().GetData()).astype(np.float64)
        fe_tris = numpy_support.vtk_to_numpy(fe_out.GetPolys().GetConnectivityArray()).reshape(-1, 3)

        pts, tris = read_ply(ply)
        if args.times_only:
            ours_d = fe_d = {"pixels_both": 0, "missing": 0, "extra": 0, "mean_cells": None, "p99_cells": None, "max_cells": None}
            ours_c = fe_c = {"points": 0, "mean_cells": None, "p99_cells": None, "max_cells": None}
        else:
            pfm = os.path.join(tmp, "ref.pfm")
            run([args.render] + common + ["--reference", "--ortho", "--size", f"{args.size}x{args.size}", "--depth", pfm])
            ref = read_pfm(pfm).astype(np.float64)
            cell = float(h.min())
            ours_pd, fe_pd = polydata(pts, tris), polydata(fe_pts, fe_tris)
            ours_d = compare(ray_depths(ours_pd, lo, hi, args.size, args.size), ref, cell)
            fe_d = compare(ray_depths(fe_pd, lo, hi, args.size, args.size), ref, cell)
            ours_c = closest_distances(ours_pd, ref, lo, hi, args.size, args.size, cell)
            fe_c = closest_distances(fe_pd, ref, lo, hi, args.size, args.size, cell)
        row = {
            "input": os.path.basename(inp), "grid": [int(d) for d in dims], "iso": iso_v, "cell": [float(v) for v in h],
            "ours": {"vertices": int(m["vertices"]), "triangles": int(m["triangles"]), "mesh_ms": m["mesh_ms"],
                     "write_ms": m["write_ms"], "all_mesh_ms": [r["mesh"]["mesh_ms"] for r in runs], "refine": m["refine"], "topology_cubes": m["topology_cubes"], "chords": m.get("chords"),
                     "max_residual_rel": m["max_residual_rel"], "ray": ours_d, "closest": ours_c},
            "vtk_flying_edges": {"vertices": int(fe_out.GetNumberOfPoints()), "triangles": int(fe_out.GetNumberOfCells()),
                                 "ms": min(fe_ms), "all_ms": fe_ms, "cold_ms": min(fe_cold), "all_cold_ms": fe_cold,
                                 "ray": fe_d, "closest": fe_c},
        }
        if name and true_distance(name, pts) is not None:
            row["ours"]["true_max"] = float(true_distance(name, pts).max())
            row["vtk_flying_edges"]["true_max"] = float(true_distance(name, fe_pts).max())
        rows.append(row)
        print(json.dumps(row), flush=True)

    meta = {"threads_polyiso": runs[0]["threads"], "load_average": list(os.getloadavg()), "times_only": args.times_only, "vtk": vtk.vtkVersion.GetVTKVersion(),
            "vtk_smp_backend": vtk.vtkSMPTools.GetBackend(), "repeats": args.repeats, "rays": args.size}
    with open(args.out + ".json", "w") as f:
        json.dump({"meta": meta, "rows": rows}, f, indent=1)
    fmt = lambda v, p=3: "—" if v is None else f"{v:.{p}f}"
    lines = ["| input | grid | iso | vertices ours / FE | ms ours (mesh) / FE cold / FE warm | ratio cold / warm | ray distance mean ours / FE (cells) | p99 ours / FE | max ours / FE | closest-point mean ours / FE (cells) | p99 ours / FE | max ours / FE | true max ours / FE | refine, topology cubes | residual (rel) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        o, v = r["ours"], r["vtk_flying_edges"]
        true = f"{o['true_max']:.2e} / {v['true_max']:.2e}" if "true_max" in o else "—"
        lines.append(f"| {r['input']} | {'x'.join(map(str, r['grid']))} | {r['iso']:g} | {o['vertices']} / {v['vertices']} | "
                     f"{o['mesh_ms']:.0f} / {v['cold_ms']:.0f} / {v['ms']:.0f} | {o['mesh_ms'] / v['cold_ms']:.2f} / {o['mesh_ms'] / v['ms']:.2f} | {fmt(o['ray']['mean_cells'], 4)} / {fmt(v['ray']['mean_cells'], 4)} | "
                     f"{fmt(o['ray']['p99_cells'])} / {fmt(v['ray']['p99_cells'])} | {fmt(o['ray']['max_cells'])} / {fmt(v['ray']['max_cells'])} | "
                     f"{fmt(o['closest']['mean_cells'], 4)} / {fmt(v['closest']['mean_cells'], 4)} | {fmt(o['closest']['p99_cells'])} / {fmt(v['closest']['p99_cells'])} | "
                     f"{fmt(o['closest']['max_cells'])} / {fmt(v['closest']['max_cells'])} | "
                     f"{true} | k={o['refine']}{', chords ' + str(o['chords']['tolerance'] / min(r['cell'])) + ' cells' if o.get('chords') else ''}, {o['topology_cubes']} | {o['max_residual_rel']:.1e} |")
    print("\n".join(lines))
    print(json.dumps(meta))


if __name__ == "__main__":
    main()
