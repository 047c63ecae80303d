#!/usr/bin/python3
"""Same-framing comparison with VTK 9.1 (one run, ratios only mean something within it).

The hydrogen-like field of analytic:hydrogen on [-24,24]^3, sampled at the 128^3 cell centres
(the samples the spline interpolates), isovalue 0.05, 512x512, VTK's ResetCamera + azimuth 30 +
elevation 20 (= polyiso --camera 30,20,1.932,30). Timed: VTK's GPU ray caster in isosurface mode
at its default sample distance, VTK's mesh route on an isovalue change (vtkFlyingEdges3D Update
+ polygon draw), and PolyIso Exact (polyiso-workprofile, start pass off and on, each with the
count of reference hit pixels it misses). Run under xvfb-run from the repository root after
building polyiso-workprofile; prints one JSON object.
"""
import json
import math
import os
import re
import statistics
import subprocess
import sys
import time

import numpy as np
import vtk
from vtk.util import numpy_support

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))
N, HALF, ISO, SIZE, FRAMES = 128, 24.0, 0.05, 512, 5


def samples():
    h = 2 * HALF / N
    c = -HALF + h * (np.arange(N) + 0.5)
    z, y, x = np.meshgrid(c, c, c, indexing="ij")
    r = np.sqrt(x * x + y * y + z * z)
    v = (2 * z * z - x * x - y * y) * np.exp(-r / 3) / (72 * math.exp(-2))
    img = vtk.vtkImageData()
    img.SetDimensions(N, N, N)
    img.SetSpacing(h, h, h)
    img.SetOrigin(c[0], c[0], c[0])
    arr = numpy_support.numpy_to_vtk((v * v).astype(np.float32).ravel(), deep=True)
    arr.SetName("f")
    img.GetPointData().SetScalars(arr)
    return img


def window(actor_or_volume):
    ren = vtk.vtkRenderer()
    ren.SetBackground(0.1, 0.1, 0.12)
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(SIZE, SIZE)
    win.AddRenderer(ren)
    if isinstance(actor_or_volume, vtk.vtkVolume):
        ren.AddVolume(actor_or_volume)
    else:
        ren.AddActor(actor_or_volume)
    ren.ResetCamera()
    ren.GetActiveCamera().Azimuth(30)
    ren.GetActiveCamera().Elevation(20)
    ren.ResetCameraClippingRange()
    return win


def timed_render(win):
    t0 = time.perf_counter()
    win.Render()
    win.GetZbufferDataAtPoint(0, 0)  # a read back: waits for the frame
    return (time.perf_counter() - t0) * 1e3


def vtk_raycaster(img):
    mapper = vtk.vtkGPUVolumeRayCastMapper()
    mapper.SetInputData(img)
    mapper.SetBlendModeToIsoSurface()
    prop = vtk.vtkVolumeProperty()
    prop.GetIsoSurfaceValues().SetValue(0, ISO)
    prop.ShadeOn()
    prop.SetInterpolationTypeToLinear()
    col = vtk.vtkColorTransferFunction()
    col.AddRGBPoint(0.0, 0.9, 0.8, 0.7)
    col.AddRGBPoint(1.0, 0.9, 0.8, 0.7)
    op = vtk.vtkPiecewiseFunction()
    op.AddPoint(0.0, 1.0)
    op.AddPoint(1.0, 1.0)
    prop.SetColor(col)
    prop.SetScalarOpacity(op)
    vol = vtk.vtkVolume()
    vol.SetMapper(mapper)
    vol.SetProperty(prop)
    win = window(vol)
    timed_render(win)
    return statistics.median(timed_render(win) for _ in range(FRAMES))


def vtk_mesh(img):
    fe = vtk.vtkFlyingEdges3D()
    fe.SetInputData(img)
    fe.SetValue(0, ISO)
    fe.ComputeNormalsOn()
    mapper = vtk.vtkPolyDataMapper()
    mapper.SetInputConnection(fe.GetOutputPort())
    mapper.ScalarVisibilityOff()
    actor = vtk.vtkActor()
    actor.SetMapper(mapper)
    win = window(actor)
    timed_render(win)
    draw = statistics.median(timed_render(win) for _ in range(FRAMES))
    change = []
    for k in range(FRAMES):
        fe.SetValue(0, ISO * (1.02 if k % 2 == 0 else 1.0))
        change.append(timed_render(win))  # Render updates the pipeline: extract + draw
    return draw, statistics.median(change), fe.GetOutput().GetNumberOfCells()


def polyiso():
    exe = os.path.join(ROOT, "build/tests/gl/polyiso-workprofile")
    out = subprocess.run([exe, "--datasets", "analytic:hydrogen", "--grids", str(N), "--camera", "30,20,1.932,30",
                          "--iso", str(ISO), "--size", f"{SIZE}x{SIZE}", "--frames", str(FRAMES), "--reference"],
                         capture_output=True, text=True, check=True)
    res = {}
    for line in out.stdout.splitlines():
        cols = [c.strip() for c in line.strip("|").split("|")]
        if len(cols) > 4 and cols[0] == "hydrogen":
            res[cols[2]] = {"frame_ms": float(cols[3])}
    for m in re.finditer(r"start pass (\w+): reference hits (\d+), missed (\d+), extra (\d+)", out.stderr):
        res[m.group(1)].update(reference_hits=int(m.group(2)), missed=int(m.group(3)), extra=int(m.group(4)))
    return res


def main():
    img = samples()
    rounds = []
    for _ in range(2):  # interleaved, twice
        rc = vtk_raycaster(img)
        draw, change, tris = vtk_mesh(img)
        pi = polyiso()
        rounds.append({"vtk_gpu_raycaster_ms": rc, "vtk_mesh_draw_ms": draw, "vtk_mesh_iso_change_ms": change,
                       "vtk_mesh_triangles": tris, "polyiso": pi,
                       "exact_over_raycaster": {k: v["frame_ms"] / rc for k, v in pi.items()},
                       "exact_over_mesh_iso_change": {k: v["frame_ms"] / change for k, v in pi.items()}})
    print(json.dumps({"machine": os.uname().nodename, "load": os.getloadavg(), "rounds": rounds}, indent=1))


if __name__ == "__main__":
    sys.exit(main())
