#!/usr/bin/python3
"""Does a lattice half a cell off the samples lose ch2bet's voxel-sized features? (issue 19)

Our k = 1 mesher's lattice points are the cell corners, half a cell off the samples; flying edges'
lattice is the samples. This runs flying edges twice on ch2bet at iso 46: on the samples, and on
the mean of each 2 x 2 x 2 block of samples (the values at the interior cell corners, a field
smoothed as a corner lattice sees it). For each mesh it reports the nearest-point distance from
the reference tracer's hits (192^2 ortho rays) to the mesh, in cells, as
scripts/bench-mesh-export.py does. If the corner-lattice mesh is as far from the ray-cast surface
as our k = 1 mesh (docs/bench/mesh-export.md), the offset, not the spline, explains that gap.

Run from the repository root after building polyiso-render; needs /usr/bin/python3 with vtk
(python3-vtk9) and numpy.
"""
import importlib.util
import json
import os
import subprocess
import tempfile

import numpy as np
import vtk
from vtk.util import numpy_support

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
spec = importlib.util.spec_from_file_location("bench", os.path.join(ROOT, "scripts/bench-mesh-export.py"))
bench = importlib.util.module_from_spec(spec)
spec.loader.exec_module(bench)


def main():
    volume = os.path.join(ROOT, "tests/data/volumes/ch2bet.nii.gz")
    render = os.path.join(ROOT, "build/demo/polyiso-render")
    pfm = os.path.join(tempfile.mkdtemp(prefix="polyiso-lattice-"), "ref.pfm")
    info = json.loads(subprocess.run([render, volume, "--iso", "46", "--reference", "--ortho", "--size", "192x192",
                                      "--depth", pfm, "--json"], check=True, capture_output=True, text=True).stdout)
    lo, hi = np.array(info["domain"]["lo"]), np.array(info["domain"]["hi"])
    dims = np.array(info["grid"])
    h = (hi - lo) / dims
    ref = bench.read_pfm(pfm).astype(np.float64)
    reader = vtk.vtkNIFTIImageReader()
    reader.SetFileName(volume)
    reader.Update()
    a = numpy_support.vtk_to_numpy(reader.GetOutput().GetPointData().GetScalars()).astype(np.float32)
    a = a.reshape(dims[2], dims[1], dims[0])

    def flying_edges(samples, origin):
        img = vtk.vtkImageData()
        img.SetDimensions(samples.shape[2], samples.shape[1], samples.shape[0])
        img.SetOrigin(*origin)
        img.SetSpacing(*h)
        img.GetPointData().SetScalars(numpy_support.numpy_to_vtk(samples.ravel(), deep=True))
        fe = vtk.vtkFlyingEdges3D()
        fe.SetInputData(img)
        fe.SetValue(0, 46.0)
        fe.Update()
        out = fe.GetOutput()
        d = bench.closest_distances(out, ref, lo, hi, 192, 192, float(h.min()))
        d["vertices"] = int(out.GetNumberOfPoints())
        return d

    corners = sum(a[z:z + a.shape[0] - 1, y:y + a.shape[1] - 1, x:x + a.shape[2] - 1]
                  for z in (0, 1) for y in (0, 1) for x in (0, 1)) / 8.0
    print(json.dumps({"samples": flying_edges(a, lo + 0.5 * h),
                      "corner_means": flying_edges(corners.astype(np.float32), lo + h)}))


if __name__ == "__main__":
    main()
