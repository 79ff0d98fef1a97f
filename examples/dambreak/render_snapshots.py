#!/usr/bin/env python3
"""Render particle snapshots of an `sph-dambreak` run to PNG pictures, headlessly, with VTK.

Reads RUN/particles.pvd (written with --vtk-every S), picks for each requested time the
snapshot nearest to it, and draws from one fixed oblique camera:

  * the fluid particles (kind == 0) as small shaded spheres of radius dx/2, coloured by
    |velocity| (or by pressure, --field pressure) on a fixed colour range with a colour bar,
    so that pictures of different instants and runs are comparable;
  * the boundary particles of the obstacles (boundary particles inside the tank, above its
    floor) in light grey, and those of the floor faintly; the tank walls are not drawn, the
    tank is shown as an outline, so that nothing hides the water;
  * the snapshot's time in the upper-left corner.

With --mirror-y Y (for runs made with --half, whose plane of symmetry is y = 0.5 in the MARIN
tank) every particle at y <= Y is also drawn mirrored about y = Y, so the picture shows the
full tank; boundary particles beyond the plane (the floor's support for the mirrored ghosts)
are dropped first. --mirror-y auto (the default) mirrors about the tank's mid-width when
RUN/run.json says the run used --half.

The tank size is read from the scene file (--scene, default marin.toml beside this script):
only [tank] size is used, to tell floor, walls and obstacles apart and to draw the outline.

Outputs OUT/PREFIX_t<time>.png for each time (the requested time: dambreak_t0.4.png), and
with --montage NAME.png one picture holding every requested time in a grid of tiles with one
shared colour bar below.

Usage (Debian 12; see docs/visualisation.md):

    apt-get install python3-vtk9 python3-numpy xvfb xauth
    /usr/bin/python3 examples/dambreak/render_snapshots.py RUN_DIR \\
        --times 0 0.4 0.6 1.2 --out docs/images --prefix dambreak \\
        --montage docs/images/dambreak_snapshots.png

Debian's VTK 9.1 renders through X only (no EGL or OSMesa build), so without a display the
script runs itself again under `xvfb-run -a` (package xvfb, whose xvfb-run needs xauth);
`xvfb-run -a /usr/bin/python3 render_snapshots.py ...` does the same explicitly. Use
Debian's /usr/bin/python3: python3-vtk9 is not importable from another Python (pyenv, venv).

Options:
    RUN_DIR                 folder holding particles.pvd
    --times T ...           physical times in seconds; each picks the nearest snapshot
                            [every snapshot]
    --out DIR               output folder for the single pictures [RUN_DIR/pictures]
    --prefix NAME           file name prefix [dambreak]
    --montage FILE          also write all the times as one grid picture
    --montage-cols N        columns of the montage grid [2]
    --size W H              picture size in pixels [1200 700]; montage tiles get W/cols
                            wide, same aspect
    --field NAME            velocity (|velocity| in m/s) | pressure (Pa) [velocity]
    --range LO HI           colour range [0 4] for velocity, [0 10000] for pressure
    --mirror-y Y|auto|none  mirror the particles about the plane y = Y [auto]
    --scene FILE            scene TOML giving [tank] size [marin.toml beside this script]
    --radius R              sphere radius in metres [dx/2, dx from RUN/run.json, else 0.01]
    --camera PX PY PZ FX FY FZ  camera position and focal point [an oblique view from the
                            -y side, fitted to the tank]
    --zoom F                camera zoom of the default view [1.6]
    --no-floor              do not draw the floor particles
    --shade-steps N         shading bands on each sphere, 0 = smooth [3]; smooth shading
                            makes the PNGs about twice as large
    --levels N              levels per colour channel in the PNG, 2..256 [64]: 64 looks
                            the same as 256 and saves ~20 % of the file size; 32 shows
                            banding in the colour bar

Rendering 4 pictures and a montage of a 26,500-particle run takes about 10 s on one core.

Needs python3-vtk9 (VTK 9.1 with Python bindings) and python3-numpy.
"""

import argparse
import json
import math
import os
import shutil
import sys
import xml.etree.ElementTree as ET

try:
    import tomllib
except ImportError:  # Python < 3.11
    tomllib = None

try:
    import numpy as np
    import vtk
    from vtk.util.numpy_support import numpy_to_vtk, vtk_to_numpy
except ImportError as e:
    sys.exit(f"render_snapshots.py: {e}; needs Debian's python3-vtk9 and python3-numpy, "
             "run with /usr/bin/python3 (see docs/visualisation.md)")

HERE = os.path.dirname(os.path.abspath(__file__))

# viridis, sampled at 11 points: perceptually uniform, readable in grey and by the colour blind
VIRIDIS = [(0.267, 0.005, 0.329), (0.283, 0.141, 0.458), (0.254, 0.265, 0.530),
           (0.207, 0.372, 0.553), (0.164, 0.471, 0.558), (0.128, 0.567, 0.551),
           (0.135, 0.659, 0.518), (0.267, 0.749, 0.441), (0.478, 0.821, 0.318),
           (0.741, 0.873, 0.150), (0.993, 0.906, 0.144)]

# Shade each point splat as a sphere (after ParaView's "Point Gaussian" sphere shader), its
# shading in STEPS bands (--shade-steps): smooth shading makes nearly every pixel differ and
# the PNGs about twice as large for little gain at this size.
SPHERE_SPLAT = """
//VTK::Color::Impl
float dist = dot(offsetVCVSOutput.xy, offsetVCVSOutput.xy);
if (dist > 1.0) {
  discard;
} else {
  float nz = sqrt(1.0 - dist);
  if (STEPS > 0.0) nz = ceil(nz * STEPS) / STEPS;
  ambientColor *= 0.45 + 0.55 * nz;
  diffuseColor *= nz;
}
"""


def fail(msg):
    sys.exit(f"render_snapshots.py: {msg}")


def read_pvd(run):
    """[(time, path)] of RUN/particles.pvd, in time order."""
    pvd = os.path.join(run, "particles.pvd")
    if not os.path.isfile(pvd):
        fail(f"{pvd} not found (run sph-dambreak with --vtk-every S)")
    out = []
    for ds in ET.parse(pvd).getroot().iter("DataSet"):
        out.append((float(ds.get("timestep")), os.path.join(run, ds.get("file"))))
    if not out:
        fail(f"{pvd} lists no snapshot")
    return sorted(out)


def read_tank(scene):
    if tomllib is None:
        fail("reading the scene needs Python 3.11 (tomllib)")
    try:
        with open(scene, "rb") as f:
            size = tomllib.load(f)["tank"]["size"]
    except (OSError, KeyError, tomllib.TOMLDecodeError) as e:
        fail(f"scene {scene}: cannot read [tank] size: {e}")
    return [float(s) for s in size]


def read_run_json(run):
    try:
        with open(os.path.join(run, "run.json")) as f:
            return json.load(f)
    except (OSError, ValueError):
        return {}


def read_snapshot(path):
    reader = vtk.vtkXMLUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    grid = reader.GetOutput()
    if grid.GetNumberOfPoints() == 0:
        fail(f"{path}: no particles")
    pd = grid.GetPointData()
    arrays = {}
    for name in ("velocity", "pressure", "kind"):
        a = pd.GetArray(name)
        if a is None:
            fail(f"{path}: no point field '{name}'")
        arrays[name] = vtk_to_numpy(a).astype(np.float64)
    return vtk_to_numpy(grid.GetPoints().GetData()).astype(np.float64), arrays


def mirrored(points, values, y0):
    """Keep the points at y <= y0 and add their mirror images about y = y0."""
    keep = points[:, 1] <= y0 + 1e-6
    p, v = points[keep], [a[keep] for a in values]
    off = p[:, 1] < y0 - 1e-6  # points on the plane are their own images
    q = p[off].copy()
    q[:, 1] = 2.0 * y0 - q[:, 1]
    return np.vstack([p, q]), [np.concatenate([a, a[off]]) for a in v]


def polydata(points, scalars=None):
    pts = vtk.vtkPoints()
    pts.SetData(numpy_to_vtk(np.ascontiguousarray(points, dtype=np.float32), deep=True))
    pd = vtk.vtkPolyData()
    pd.SetPoints(pts)
    if scalars is not None:
        s = numpy_to_vtk(np.ascontiguousarray(scalars, dtype=np.float32), deep=True)
        s.SetName("scalar")
        pd.GetPointData().SetScalars(s)
    return pd


def lookup_table(lo, hi):
    lut = vtk.vtkColorTransferFunction()
    for i, c in enumerate(VIRIDIS):
        lut.AddRGBPoint(lo + (hi - lo) * i / (len(VIRIDIS) - 1), *c)
    lut.ClampingOn()
    return lut


def sphere_actor(pd, radius, steps, lut=None, colour=None, opacity=1.0):
    mapper = vtk.vtkPointGaussianMapper()
    mapper.SetInputData(pd)
    mapper.SetScaleFactor(radius)
    mapper.EmissiveOff()
    mapper.SetSplatShaderCode(SPHERE_SPLAT.replace("STEPS", f"{float(steps):.1f}"))
    if lut is not None:
        mapper.SetLookupTable(lut)
        mapper.SetScalarModeToUsePointData()
        mapper.ScalarVisibilityOn()
    else:
        mapper.ScalarVisibilityOff()
    actor = vtk.vtkActor()
    actor.SetMapper(mapper)
    if colour is not None:
        actor.GetProperty().SetColor(*colour)
    actor.GetProperty().SetOpacity(opacity)
    return actor


class Scene:
    """Everything of one snapshot that goes into a renderer."""

    def __init__(self, path, time, args, tank, mirror_y):
        self.time = time
        points, a = read_snapshot(path)
        vel, pres, kind = a["velocity"], a["pressure"], a["kind"]
        if args.field == "velocity":
            scalar = np.linalg.norm(vel.reshape(-1, 3), axis=1)
        else:
            scalar = pres
        if mirror_y is not None:
            points, (scalar, kind) = mirrored(points, [scalar, kind], mirror_y)
        fluid = kind < 0.5
        lx, ly, _ = tank
        eps = 1e-6
        inside = ((points[:, 0] > eps) & (points[:, 0] < lx - eps) &
                  (points[:, 1] > eps) & (points[:, 1] < ly - eps))
        obstacle = ~fluid & inside & (points[:, 2] > eps)
        floor = ~fluid & inside & (points[:, 2] <= eps)
        # of the floor only its top layer: the lower ones are hidden anyway
        if floor.any():
            ztop = points[floor, 2].max()
            floor &= points[:, 2] > ztop - 0.5 * args.radius
        self.fluid = polydata(points[fluid], scalar[fluid])
        self.obstacle = polydata(points[obstacle])
        self.floor = polydata(points[floor]) if args.floor else None
        self.n_fluid = int(fluid.sum())

    def add_to(self, renderer, args, tank, lut, font_size):
        renderer.AddActor(sphere_actor(self.fluid, args.radius, args.shade_steps, lut=lut))
        if self.obstacle.GetNumberOfPoints():
            renderer.AddActor(sphere_actor(self.obstacle, args.radius, args.shade_steps,
                                           colour=(0.62, 0.62, 0.66)))
        if self.floor is not None and self.floor.GetNumberOfPoints():
            renderer.AddActor(sphere_actor(self.floor, 0.6 * args.radius, args.shade_steps,
                                           colour=(0.80, 0.80, 0.82), opacity=0.35))
        outline = vtk.vtkOutlineSource()
        outline.SetBounds(0, tank[0], 0, tank[1], 0, tank[2])
        om = vtk.vtkPolyDataMapper()
        om.SetInputConnection(outline.GetOutputPort())
        oa = vtk.vtkActor()
        oa.SetMapper(om)
        oa.GetProperty().SetColor(0.25, 0.25, 0.25)
        oa.GetProperty().SetLineWidth(1.5)
        renderer.AddActor(oa)
        text = vtk.vtkTextActor()
        text.SetInput(f"t = {self.time:.2f} s")
        tp = text.GetTextProperty()
        tp.SetFontSize(font_size)
        tp.SetColor(0.1, 0.1, 0.1)
        tp.BoldOn()
        text.GetPositionCoordinate().SetCoordinateSystemToNormalizedViewport()
        text.GetPositionCoordinate().SetValue(0.02, 0.90)
        renderer.AddActor2D(text)


def scalar_bar(lut, args, font_size, x, y, width, height):
    """A horizontal colour bar at (x, y) of its viewport, width and height in viewport units."""
    bar = vtk.vtkScalarBarActor()
    bar.SetLookupTable(lut)
    bar.SetTitle("velocity magnitude (m/s)" if args.field == "velocity" else "pressure (Pa)")
    bar.SetOrientationToHorizontal()
    bar.SetTextPositionToPrecedeScalarBar()  # labels below the bar, the title above
    bar.SetNumberOfLabels(5)
    step = (args.range[1] - args.range[0]) / 4
    bar.SetLabelFormat("%.0f" if abs(step - round(step)) < 1e-9 else "%.3g")
    bar.UnconstrainedFontSizeOn()
    for tp in (bar.GetTitleTextProperty(), bar.GetLabelTextProperty()):
        tp.SetColor(0.1, 0.1, 0.1)
        tp.ShadowOff()
        tp.ItalicOff()
        tp.SetFontSize(font_size)
    bar.GetTitleTextProperty().BoldOn()
    bar.GetLabelTextProperty().BoldOff()
    pos = bar.GetPositionCoordinate()
    pos.SetCoordinateSystemToNormalizedViewport()
    pos.SetValue(x, y)
    bar.SetWidth(width)
    bar.SetHeight(height)
    bar.SetBarRatio(0.25)
    return bar


def set_camera(renderer, args, tank):
    cam = renderer.GetActiveCamera()
    if args.camera:
        cam.SetPosition(*args.camera[:3])
        cam.SetFocalPoint(*args.camera[3:])
        cam.SetViewUp(0, 0, 1)
        cam.SetViewAngle(30)
    else:
        lx, ly, lz = tank
        cam.SetFocalPoint(0.5 * lx, 0.5 * ly, 0.42 * lz)
        cam.SetPosition(0.5 * lx + 0.12, 0.5 * ly - 1.0, 0.42 * lz + 0.55)
        cam.SetViewUp(0, 0, 1)
        cam.SetViewAngle(30)
        renderer.ResetCamera(0, lx, 0, ly, 0, lz)
        cam.Zoom(args.zoom)
    renderer.ResetCameraClippingRange()


def new_window(width, height):
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(width, height)
    win.SetMultiSamples(8)
    return win


def light_renderer(win, viewport):
    ren = vtk.vtkRenderer()
    ren.SetViewport(*viewport)
    ren.SetBackground(1, 1, 1)
    win.AddRenderer(ren)
    return ren


def write_png(win, path, levels):
    win.Render()
    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.ReadFrontBufferOff()
    grab.SetInputBufferTypeToRGB()
    grab.Update()
    image = grab.GetOutput()
    if levels < 256:
        # fewer levels per channel: smaller PNGs; no visible banding down to ~64
        a = vtk_to_numpy(image.GetPointData().GetScalars())
        step = 255.0 / (levels - 1)
        a[:] = (np.round(np.round(a / step) * step)).astype(a.dtype)
        image.GetPointData().GetScalars().Modified()
    writer = vtk.vtkPNGWriter()
    writer.SetCompressionLevel(9)
    writer.SetFileName(path)
    writer.SetInputData(image)
    writer.Write()
    print(f"wrote {path} ({os.path.getsize(path) // 1024} KiB)")


def ensure_display():
    """Debian's VTK renders through X: without a display, run again under xvfb-run."""
    if os.environ.get("DISPLAY") or os.environ.get("RENDER_SNAPSHOTS_NO_XVFB"):
        return
    if vtk.vtkRenderWindow().GetClassName() != "vtkXOpenGLRenderWindow":
        return  # an EGL or OSMesa build renders off screen by itself
    xvfb = shutil.which("xvfb-run")
    if xvfb is None:
        fail("no X display and no xvfb-run: apt-get install xvfb xauth "
             "(Debian's VTK renders through X only)")
    os.environ["RENDER_SNAPSHOTS_NO_XVFB"] = "1"
    argv = [xvfb, "-a", "-s", "-screen 0 1920x1200x24", sys.executable,
            os.path.abspath(__file__)] + sys.argv[1:]
    sys.stdout.flush()
    os.execv(xvfb, argv)


def parse_args():
    p = argparse.ArgumentParser(
        description="Render sph-dambreak particle snapshots (particles.pvd) to PNG.",
        epilog="See the module docstring and docs/visualisation.md.")
    p.add_argument("run", help="folder holding particles.pvd")
    p.add_argument("--times", type=float, nargs="+", help="times [s]; nearest snapshot each")
    p.add_argument("--out", help="output folder [RUN/pictures]")
    p.add_argument("--prefix", default="dambreak")
    p.add_argument("--montage", help="also write every time as one grid picture")
    p.add_argument("--montage-cols", type=int, default=2)
    p.add_argument("--size", type=int, nargs=2, default=[1200, 700], metavar=("W", "H"))
    p.add_argument("--field", choices=("velocity", "pressure"), default="velocity")
    p.add_argument("--range", type=float, nargs=2, metavar=("LO", "HI"))
    p.add_argument("--mirror-y", default="auto", help="Y, auto or none [auto]")
    p.add_argument("--scene", default=os.path.join(HERE, "marin.toml"))
    p.add_argument("--radius", type=float)
    p.add_argument("--camera", type=float, nargs=6,
                   metavar=("PX", "PY", "PZ", "FX", "FY", "FZ"))
    p.add_argument("--shade-steps", type=int, default=3)
    p.add_argument("--levels", type=int, default=64)
    p.add_argument("--zoom", type=float, default=1.6)
    p.add_argument("--no-floor", dest="floor", action="store_false")
    args = p.parse_args()
    if args.range is None:
        args.range = [0.0, 4.0] if args.field == "velocity" else [0.0, 10000.0]
    if not args.range[0] < args.range[1]:
        p.error("--range: LO must be below HI")
    if args.montage_cols < 1:
        p.error("--montage-cols must be >= 1")
    if args.shade_steps < 0:
        p.error("--shade-steps must be >= 0")
    if not 2 <= args.levels <= 256:
        p.error("--levels must be in [2, 256]")
    if args.zoom <= 0:
        p.error("--zoom must be > 0")
    if min(args.size) < 50:
        p.error("--size: at least 50 x 50")
    return args


def time_tag(t):
    """0 -> "0.0", 0.4 -> "0.4", 0.45 -> "0.45": one decimal unless more are needed."""
    return f"{t:.1f}" if abs(t - round(t, 1)) < 1e-9 else f"{t:g}"


def main():
    args = parse_args()
    snaps = read_pvd(args.run)
    tank = read_tank(args.scene)
    info = read_run_json(args.run)
    if args.radius is None:
        args.radius = 0.5 * float(info.get("dx", 0.02))
    if args.mirror_y == "auto":
        half = info.get("composition", {}).get("half", False)
        mirror_y = 0.5 * tank[1] if half else None
    elif args.mirror_y == "none":
        mirror_y = None
    else:
        try:
            mirror_y = float(args.mirror_y)
        except ValueError:
            fail(f"--mirror-y {args.mirror_y}: a number, auto or none")
    ensure_display()
    times = args.times if args.times else [t for t, _ in snaps]
    chosen = []
    for t in times:
        st, path = min(snaps, key=lambda s: abs(s[0] - t))
        if abs(st - t) > 0.05:
            print(f"note: t = {t} s: nearest snapshot is at {st:.4f} s")
        chosen.append((t, st, path))
    out = args.out or os.path.join(args.run, "pictures")
    os.makedirs(out, exist_ok=True)
    lut = lookup_table(*args.range)
    width, height = args.size

    scenes = []
    for t, st, path in chosen:
        scene = Scene(path, st, args, tank, mirror_y)
        scenes.append(scene)
        win = new_window(width, height)
        ren = light_renderer(win, (0, 0, 1, 1))
        font = max(12, height // 28)
        scene.add_to(ren, args, tank, lut, font)
        ren.AddActor2D(scalar_bar(lut, args, font, 0.55, 0.80, 0.40, 0.17))
        set_camera(ren, args, tank)
        write_png(win, os.path.join(out, f"{args.prefix}_t{time_tag(t)}.png"), args.levels)
        win.Finalize()

    if args.montage:
        # tiles of the single pictures' aspect in a grid, a strip below with the colour bar
        cols = min(args.montage_cols, len(scenes))
        rows = math.ceil(len(scenes) / cols)
        tile_w = width // cols
        tile_h = round(tile_w * height / width)
        font = max(12, tile_h // 18)
        strip_h = 5 * font
        total_h = rows * tile_h + strip_h
        win = new_window(cols * tile_w, total_h)
        split = strip_h / total_h
        for i, scene in enumerate(scenes):
            r, c = divmod(i, cols)
            y1 = 1.0 - (1.0 - split) * r / rows
            y0 = 1.0 - (1.0 - split) * (r + 1) / rows
            ren = light_renderer(win, (c / cols, y0, (c + 1) / cols, y1))
            scene.add_to(ren, args, tank, lut, font)
            set_camera(ren, args, tank)
        strip = light_renderer(win, (0, 0, 1, split))
        strip.AddActor2D(scalar_bar(lut, args, font, 0.3, 0.05, 0.4, 0.9))
        os.makedirs(os.path.dirname(os.path.abspath(args.montage)), exist_ok=True)
        write_png(win, args.montage, args.levels)
        win.Finalize()

if __name__ == "__main__":
    main()
