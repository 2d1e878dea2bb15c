"""The ParaView pipeline behind every script in this folder, and a macro for the ParaView GUI.

A polydem run directory holds run.pvd, a collection whose part 0 is the particle frame and part 1 the
wall frame of each time (the frame contract, solver/polydem/output_contract.hpp). The pipeline reads it
with ParaView's PVD reader, so a run is a time series and one picture is the series at one time:

  particles: spheres and clusters are points (one per sphere or sub-sphere) with a `radius` array and are
             drawn as sphere glyphs of that radius; polyhedra are VTK_POLYHEDRON cells (their points have
             radius 0) and are drawn as their faces. Both are coloured by `vertical_velocity` (per point
             for glyphs, per cell for polyhedra) through one colour map with one fixed range, so pictures
             of different shapes and runs compare.
  walls:     the wall triangles reduced to their outline (boundary and feature edges).
  view:      from the front (looking along +y), parallel projection, white background, colour bar in m/s.

A thin slab (|y| <= slab / 2 for the body centres) shows the interior instead of the bodies against the
front wall.

Used as a module by snapshot.py, grid.py, zones.py and movie.py. Run as a macro inside the ParaView GUI
(Macros > Import new macro..., then open a run's run.pvd, select it, click the macro), it builds the same
view of that run in the active view and moves the time to 0.5 s after the orifice is fully open.

pvpython exits 0 and writes a blank PNG when a data file is missing, so every file is checked here first
and every failure ends the script with exit code 2 and one line naming the file (the project's
convention); an unexpected exception is exit code 70.
"""

import json
import os
import sys
import traceback
import xml.etree.ElementTree as ElementTree

from paraview import simple

PARTICLES_PART = 0  # output_contract.hpp: kPvdParticlesPart
WALLS_PART = 1  # kPvdWallsPart
SNAPSHOT_DELAY = 0.5  # s after the orifice is fully open: the paper's Figs. 11, 13, 15
DEFAULT_RANGE = (-1.0, 0.0)  # m/s, vertical velocity: the same for every shape so pictures compare
TIME_TOLERANCE = 1e-9  # s, as postproc's kTimeTolerance
SHAPE_ORDER = ["sphere", "cls1", "cls2", "cls3", "ps1", "ps2", "ps3"]
ZONE_NAMES = {-1: "outside", 0: "empty", 1: "stagnant", 2: "flowing"}
ZONE_COLOURS = {-1: (0.55, 0.55, 0.55), 0: (0.92, 0.92, 0.92), 1: (0.17, 0.35, 0.75), 2: (0.95, 0.55, 0.1)}

# The camera is set here for every picture; ParaView would otherwise reset it at a view's first render.
simple._DisableFirstRenderCameraReset()


class ViewError(Exception):
    """Bad input: the script ends with exit code 2 and this message."""


def main(program, body):
    """Runs body() and maps failures to the project's exit codes."""
    try:
        body()
    except ViewError as error:
        print("%s: %s" % (program, error), file=sys.stderr)
        sys.exit(2)
    except SystemExit:
        raise
    except Exception:  # a bug here, not bad input
        traceback.print_exc()
        print("%s: internal error" % program, file=sys.stderr)
        sys.exit(70)


def read_collection(pvd):
    """{part: [(time, absolute file), ...] ascending in time} of a ParaView collection."""
    if not os.path.isfile(pvd):
        raise ViewError("%s: missing; a run directory holds the run.pvd the solver writes" % pvd)
    try:
        root = ElementTree.parse(pvd).getroot()
    except ElementTree.ParseError as error:
        raise ViewError("%s: not readable XML (%s)" % (pvd, error))
    if root.tag != "VTKFile" or root.get("type") != "Collection":
        raise ViewError('%s: not a VTK collection (expected <VTKFile type="Collection">)' % pvd)
    parts = {}
    base = os.path.dirname(os.path.abspath(pvd))
    for number, entry in enumerate(root.iter("DataSet"), start=1):
        try:
            time = float(entry.get("timestep"))
            part = int(entry.get("part", "0"))
            name = entry.get("file")
        except (TypeError, ValueError):
            raise ViewError("%s: DataSet %d needs a numeric timestep, an integer part and a file" % (pvd, number))
        if name is None:
            raise ViewError("%s: DataSet %d has no file" % (pvd, number))
        parts.setdefault(part, []).append((time, os.path.normpath(os.path.join(base, name))))
    if not parts.get(PARTICLES_PART):
        raise ViewError('%s: lists no particle frames (DataSet part="0")' % pvd)
    for entries in parts.values():
        entries.sort()
    return parts


def read_run_json(run_dir):
    """The run's run.json as a dict, or None when the directory has none (synthetic runs)."""
    path = os.path.join(run_dir, "run.json")
    if not os.path.isfile(path):
        return None
    try:
        with open(path) as stream:
            return json.load(stream)
    except ValueError as error:
        raise ViewError("%s: not JSON (%s)" % (path, error))


def scene_text(run, key, default=""):
    """A scene value of run.json as text: the solver writes numbers as JSON numbers (whole ones as
    integers) and choices as strings; files from before run_json_version hold every value as text."""
    value = run.get("scene", {}).get(key) if run else None
    if value is None:
        return default
    if isinstance(value, bool) or isinstance(value, float):
        return json.dumps(value)
    return str(value)


def scene_number(run, key, default):
    """A number from run.json's resolved scene (a JSON number, or text in older files), or default
    without run.json."""
    if run is None:
        return default
    text = run.get("scene", {}).get(key)
    try:
        return float(text)
    except (TypeError, ValueError):
        raise ViewError("run.json: scene key '%s' is %r, expected a number" % (key, text))


def frame_field(path, name):
    """One field-data value of a particle frame (the contract's time, gate_open_end_time, ...)."""
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

    if not os.path.isfile(path):
        raise ViewError("%s: missing" % path)
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    fields = reader.GetOutput().GetFieldData()
    array = fields.GetArray(name) if fields is not None else None
    if array is None or array.GetNumberOfTuples() != 1:
        raise ViewError("%s: no field data '%s' (not a polydem particle frame?)" % (path, name))
    return array.GetValue(0)


class Run:
    """What the pictures need to know about one run directory."""

    def __init__(self, run_dir, pvd_name="run.pvd"):
        if not os.path.isdir(run_dir):
            raise ViewError("%s: is not a directory" % run_dir)
        self.dir = os.path.abspath(run_dir)
        self.pvd = os.path.join(self.dir, pvd_name)
        self.parts = read_collection(self.pvd)
        self.times = [time for time, _ in self.parts[PARTICLES_PART]]
        self.json = read_run_json(self.dir)
        self.shape = scene_text(self.json, "particles.shape")
        self.design = scene_text(self.json, "hopper.design")
        self.contact_points = scene_text(self.json, "polyhedra.contact_points")
        first_file = self.parts[PARTICLES_PART][0][1]
        self.gate_open_end = frame_field(first_file, "gate_open_end_time")
        self.floor_z = frame_field(first_file, "probe_floor_z")
        self.width = scene_number(self.json, "hopper.width", None)
        self.sink_depth = scene_number(self.json, "sink.depth", 0.1)

    def label(self):
        name = self.shape.upper() if self.shape.startswith(("cls", "ps")) else self.shape
        if self.shape.startswith("ps") and self.contact_points == "1":
            name += " (#1)"
        return name or os.path.basename(self.dir)

    def frame_time(self, requested):
        """The frame time nearest to `requested`; an error outside the run's frames."""
        first, last = self.times[0], self.times[-1]
        if requested < first - TIME_TOLERANCE or requested > last + TIME_TOLERANCE:
            raise ViewError("%s: t = %.6g s is outside the frames (t = %.6g to %.6g s)" % (self.pvd, requested, first, last))
        return min(self.times, key=lambda time: abs(time - requested))

    def snapshot_time(self, delay=SNAPSHOT_DELAY):
        """The frame `delay` after the orifice is fully open."""
        return self.frame_time(self.gate_open_end + delay)

    def file_at(self, part, time):
        for frame_time, path in self.parts.get(part, []):
            if abs(frame_time - time) <= TIME_TOLERANCE * max(1.0, abs(time)):
                if not os.path.isfile(path):
                    raise ViewError("%s: missing, but listed in %s" % (path, self.pvd))
                return path
        raise ViewError("%s: no part-%d file at t = %.9g s" % (self.pvd, part, time))

    def view_box(self):
        """(x_min, x_max, z_min, z_max) of the front view: the box width, from the sink to above the fill."""
        from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

        reader = vtkXMLUnstructuredGridReader()
        reader.SetFileName(self.file_at(PARTICLES_PART, self.times[0]))
        reader.Update()
        bounds = reader.GetOutput().GetBounds()
        half = self.width / 2.0 if self.width else max(abs(bounds[0]), abs(bounds[1]))
        top = bounds[5] if reader.GetOutput().GetNumberOfPoints() > 0 else self.floor_z + 0.5
        return (-half, half, self.floor_z - self.sink_depth, top + 0.05)


def union_box(boxes):
    return (min(b[0] for b in boxes), max(b[1] for b in boxes), min(b[2] for b in boxes), max(b[3] for b in boxes))


def white_view(size):
    view = simple.CreateRenderView()
    view.ViewSize = list(size)
    view.UseColorPaletteForBackground = 0
    view.Background = [1.0, 1.0, 1.0]
    view.OrientationAxesVisibility = 0
    return view


def front_camera(view, box, size, bar_fraction=0.22):
    """Parallel front view of box, leaving bar_fraction of the width on the right for the colour bar."""
    x_min, x_max, z_min, z_max = box
    width, height = x_max - x_min, z_max - z_min
    aspect = size[0] * (1.0 - bar_fraction) / size[1]
    scale = 0.52 * max(height, width / aspect)
    # Shift the focus right so the box sits left of the bar.
    centre_x = 0.5 * (x_min + x_max) + bar_fraction * scale * size[0] / size[1]
    centre_z = 0.5 * (z_min + z_max)
    view.CameraParallelProjection = 1
    view.CameraFocalPoint = [centre_x, 0.0, centre_z]
    view.CameraPosition = [centre_x, -10.0, centre_z]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.CameraParallelScale = scale


def velocity_lut(value_range):
    lut = simple.GetColorTransferFunction("vertical_velocity")
    lut.ApplyPreset("Turbo", True)
    lut.AutomaticRescaleRangeMode = "Never"
    lut.RescaleTransferFunction(value_range[0], value_range[1])
    return lut


def zone_lut():
    lut = simple.GetColorTransferFunction("zone")
    lut.InterpretValuesAsCategories = 1
    lut.AutomaticRescaleRangeMode = "Never"
    annotations, colours = [], []
    for value in sorted(ZONE_NAMES):
        annotations += [str(value), ZONE_NAMES[value]]
        colours += list(ZONE_COLOURS[value])
    lut.Annotations = annotations
    lut.IndexedColors = colours
    return lut


def show_bar(lut, view, title, unit):
    bar = simple.GetScalarBar(lut, view)
    if lut.InterpretValuesAsCategories:
        # Category names to the right of the bar, in the strip kept free for it, not over the hopper.
        bar.TextPosition = "Ticks left/bottom, annotations right/top"
    bar.Title = title
    bar.ComponentTitle = unit
    bar.TitleColor = [0.0, 0.0, 0.0]
    bar.LabelColor = [0.0, 0.0, 0.0]
    bar.TitleFontSize = 16
    bar.LabelFontSize = 14
    bar.WindowLocation = "Any Location"
    bar.Position = [0.79, 0.25]
    bar.ScalarBarLength = 0.5
    bar.Visibility = 1
    return bar


def show_text(view, text, location="Upper Left Corner", size=16):
    source = simple.Text(Text=text)
    display = simple.Show(source, view)
    display.WindowLocation = location
    display.FontSize = size
    display.Color = [0.0, 0.0, 0.0]
    return source


class RunScene:
    """The particles and walls of one collection in one view, coloured by one array."""

    def __init__(self, run, view, colour="vertical_velocity", value_range=DEFAULT_RANGE, slab=None):
        self.run = run
        self.view = view
        self.reader = simple.PVDReader(FileName=run.pvd)
        particles = simple.MergeBlocks(Input=simple.ExtractBlock(Input=self.reader, Selectors=["/Root/Block0"]))
        walls = simple.MergeBlocks(Input=simple.ExtractBlock(Input=self.reader, Selectors=["/Root/Block1"]))
        if slab:
            centre_y = simple.Calculator(Input=particles, ResultArrayName="slab_y", Function="center_Y")
            particles = simple.Threshold(Input=centre_y, Scalars=["POINTS", "slab_y"], ThresholdMethod="Between",
                                         LowerThreshold=-slab / 2.0, UpperThreshold=slab / 2.0)
        self.particles = particles
        # Spheres and sub-spheres have radius > 0; the points of a polyhedron cell have radius 0.
        spheres = simple.Threshold(Input=particles, Scalars=["POINTS", "radius"], ThresholdMethod="Above Upper Threshold",
                                   UpperThreshold=1e-12)
        glyphs = simple.Glyph(Input=spheres, GlyphType="Sphere")
        glyphs.ScaleArray = ["POINTS", "radius"]
        glyphs.ScaleFactor = 2.0  # the glyph source is a sphere of diameter 1
        glyphs.GlyphMode = "All Points"
        glyphs.OrientationArray = ["POINTS", "No orientation array"]
        glyphs.GlyphType.ThetaResolution = 16
        glyphs.GlyphType.PhiResolution = 12
        polyhedra = simple.Threshold(Input=particles, Scalars=["POINTS", "radius"], ThresholdMethod="Below Lower Threshold",
                                     LowerThreshold=1e-12)
        outline = simple.FeatureEdges(Input=simple.ExtractSurface(Input=walls))
        outline.BoundaryEdges = 1
        outline.FeatureEdges = 1
        outline.FeatureAngle = 30.0
        outline.NonManifoldEdges = 0
        outline.ManifoldEdges = 0

        self.glyph_display = simple.Show(glyphs, view)
        simple.ColorBy(self.glyph_display, ("POINTS", colour))
        self.polyhedra_display = simple.Show(polyhedra, view)
        self.polyhedra_display.Representation = "Surface"
        simple.ColorBy(self.polyhedra_display, ("CELLS", colour))
        # After ColorBy, which would otherwise fit the range to the data of the first frame shown.
        self.lut = zone_lut() if colour == "zone" else velocity_lut(value_range)
        for display in (self.glyph_display, self.polyhedra_display):
            display.LookupTable = self.lut
        outline_display = simple.Show(outline, view)
        outline_display.ColorArrayName = [None, ""]
        outline_display.AmbientColor = [0.0, 0.0, 0.0]
        outline_display.DiffuseColor = [0.0, 0.0, 0.0]
        outline_display.LineWidth = 2.0
        self.walls = walls
        if colour == "zone":
            show_bar(self.lut, view, "zone", "")
        else:
            show_bar(self.lut, view, "vertical velocity", "(m/s)")

    def go_to(self, time):
        """Moves the view to a frame time and checks that the frame was read."""
        self.run.file_at(PARTICLES_PART, time)
        self.view.ViewTime = time
        self.walls.UpdatePipeline(time)
        self.particles.UpdatePipeline(time)
        if self.walls.GetDataInformation().GetNumberOfCells() == 0:
            raise ViewError("%s: no wall cells at t = %.6g s (unreadable wall frame?)" % (self.run.pvd, time))
        return self.particles.GetDataInformation().GetNumberOfPoints()


def save(view, path, size):
    directory = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(directory):
        raise ViewError("%s: directory does not exist" % directory)
    simple.Render(view)
    simple.SaveScreenshot(path, view, ImageResolution=list(size))
    if not os.path.isfile(path) or os.path.getsize(path) == 0:
        raise ViewError("%s: ParaView wrote no image" % path)


def compose(tiles, columns, tile_size, path):
    """Tiles (PNG paths or None for a blank tile), row by row from the top, into one PNG."""
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkFiltersCore import vtkImageAppend
    from vtkmodules.vtkIOImage import vtkPNGReader, vtkPNGWriter
    from vtkmodules.vtkCommonCore import VTK_UNSIGNED_CHAR

    def blank():
        image = vtkImageData()
        image.SetDimensions(tile_size[0], tile_size[1], 1)
        image.AllocateScalars(VTK_UNSIGNED_CHAR, 3)
        image.GetPointData().GetScalars().Fill(255)
        return image

    def image_of(tile):
        if tile is None:
            return blank()
        reader = vtkPNGReader()
        reader.SetFileName(tile)
        reader.Update()
        image = reader.GetOutput()
        if image.GetNumberOfScalarComponents() != 3:
            raise ViewError("%s: expected an RGB image" % tile)
        return image

    rows = [tiles[i:i + columns] for i in range(0, len(tiles), columns)]
    stacked = vtkImageAppend()
    stacked.SetAppendAxis(1)
    for row in reversed(rows):  # image rows run bottom to top
        line = vtkImageAppend()
        line.SetAppendAxis(0)
        for tile in row + [None] * (columns - len(row)):
            line.AddInputData(image_of(tile))
        line.Update()
        stacked.AddInputData(line.GetOutput())
    stacked.Update()
    writer = vtkPNGWriter()
    writer.SetFileName(path)
    writer.SetInputData(stacked.GetOutput())
    writer.Write()
    if not os.path.isfile(path):
        raise ViewError("%s: could not write" % path)


def run_macro():
    """The GUI macro: the polydem view of the run the selected source was read from."""
    source = simple.GetActiveSource()
    name = getattr(source, "FileName", None) if source is not None else None
    if isinstance(name, (list, tuple)):
        name = name[0] if name else None
    if not name:
        raise ViewError("select a run's run.pvd (or one of its particle frames) in the Pipeline Browser first")
    run = Run(os.path.dirname(name))
    view = simple.GetActiveViewOrCreate("RenderView")
    simple.Hide(source, view)
    scene = RunScene(run, view)
    # A run shorter than the snapshot time is shown at its last frame rather than not at all.
    time = run.frame_time(min(run.gate_open_end + SNAPSHOT_DELAY, run.times[-1]))
    animation = simple.GetAnimationScene()
    animation.UpdateAnimationUsingDataTimeSteps()
    animation.AnimationTime = time
    scene.go_to(time)
    front_camera(view, run.view_box(), view.ViewSize)
    simple.Render(view)


if __name__ != "polydem_view":
    # Run as a macro or a script in the GUI (imported by the scripts, the module is named polydem_view).
    # No sys.exit here: it would reach the GUI's interpreter, not a shell.
    try:
        run_macro()
    except ViewError as error:
        print("polydem_view macro: %s" % error, file=sys.stderr)
