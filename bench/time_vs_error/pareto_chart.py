"""Error against run time, per shape family, from time_vs_error.py's table.csv (a vtkChartXY per PNG).

usage: xvfb-run -a -s "-screen 0 1280x1024x24" pvbatch pareto_chart.py TABLE.csv OUT.png

Writes OUT.png (error = L1 distance of the discharge curves, % of the fill) and OUT_dev.png (error =
the larger of |rate deviation| and |residual deviation|, %, with the 2 % line), both against the
run's processor time on a log axis. Each family: every finished run as a point (the reference seeds
included), its Pareto front as a solid line (over the variants and the seed-1 reference they are
compared with: the runs no cheaper run beats), and its seed spread as a dashed line (a point under it
is no farther from the reference than another seed is).
"""
import csv
import math
import sys

from vtkmodules.vtkChartsCore import vtkAxis, vtkChart, vtkChartLegend, vtkChartXY, vtkPlotPoints
from vtkmodules.vtkCommonCore import vtkDoubleArray
from vtkmodules.vtkCommonDataModel import vtkTable
from vtkmodules.vtkIOImage import vtkPNGWriter
from vtkmodules.vtkRenderingContext2D import vtkPen
from vtkmodules.vtkRenderingCore import vtkWindowToImageFilter
from vtkmodules.vtkViewsContext2D import vtkContextView
import vtkmodules.vtkRenderingContextOpenGL2  # noqa: F401 (registers the context device)
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401

COLOURS = [(31, 119, 180), (214, 39, 40), (44, 160, 44), (148, 103, 189), (255, 127, 14), (140, 86, 75)]


def table(columns):
    t = vtkTable()
    for name, values in columns:
        a = vtkDoubleArray()
        a.SetName(name)
        for v in values:
            a.InsertNextValue(v)
        t.AddColumn(a)
    return t


def pareto(points):
    """The non-dominated points, cheapest first: each has less error than every cheaper one."""
    front, best = [], math.inf
    for cost, err in sorted(points):
        if err < best:
            front.append((cost, err))
            best = err
    return front


def draw(rows, error_of, spread_of, title, y_title, out, threshold=None):
    view = vtkContextView()
    view.GetRenderer().SetBackground(1.0, 1.0, 1.0)
    view.GetRenderWindow().SetSize(1100, 750)
    chart = vtkChartXY()
    view.GetScene().AddItem(chart)
    chart.SetTitle(title)
    chart.SetShowLegend(True)
    chart.GetLegend().SetHorizontalAlignment(vtkChartLegend.RIGHT)
    chart.GetLegend().SetVerticalAlignment(vtkChartLegend.TOP)
    x_axis, y_axis = chart.GetAxis(vtkAxis.BOTTOM), chart.GetAxis(vtkAxis.LEFT)
    x_axis.SetTitle("run time: processor seconds, one thread (log scale)")
    x_axis.SetLogScale(True)
    y_axis.SetTitle(y_title)
    keep = []  # the tables must outlive the render
    families = list(dict.fromkeys(r["family"] for r in rows))
    x_lo = min(float(r["cpu"]) for r in rows)
    x_hi = max(float(r["cpu"]) for r in rows)
    y_hi = 0.0
    for k, fam in enumerate(families):
        colour = COLOURS[k % len(COLOURS)]
        pts = [(float(r["cpu"]), error_of(r)) for r in rows if r["family"] == fam]
        y_hi = max([y_hi] + [e for _, e in pts])
        t = table([("cpu", [p[0] for p in pts]), (fam, [p[1] for p in pts])])
        keep.append(t)
        plot = chart.AddPlot(vtkChart.POINTS)
        plot.SetInputData(t, 0, 1)
        plot.SetColor(colour[0], colour[1], colour[2], 255)
        plot.SetMarkerStyle(vtkPlotPoints.CIRCLE)
        plot.SetMarkerSize(9)
        front = pareto([(float(r["cpu"]), error_of(r)) for r in rows
                        if r["family"] == fam and (r["variant"] != "reference" or r["seed"] == "1")])
        t = table([("cpu", [p[0] for p in front]), (fam + " Pareto front", [p[1] for p in front])])
        keep.append(t)
        line = chart.AddPlot(vtkChart.LINE)
        line.SetInputData(t, 0, 1)
        line.SetColor(colour[0], colour[1], colour[2], 255)
        line.SetWidth(2.0)
        spread = spread_of(fam)
        if spread is None:
            continue
        t = table([("cpu", [x_lo, x_hi]), (fam + " seed spread", [spread, spread])])
        keep.append(t)
        dash = chart.AddPlot(vtkChart.LINE)
        dash.SetInputData(t, 0, 1)
        dash.SetColor(colour[0], colour[1], colour[2], 255)
        dash.SetWidth(1.0)
        dash.GetPen().SetLineType(vtkPen.DASH_LINE)
    if threshold is not None:
        t = table([("cpu", [x_lo, x_hi]), ("%g %% (the criterion for a default)" % threshold,
                                          [threshold, threshold])])
        keep.append(t)
        line = chart.AddPlot(vtkChart.LINE)
        line.SetInputData(t, 0, 1)
        line.SetColor(0, 0, 0, 255)
        line.SetWidth(1.5)
        line.GetPen().SetLineType(vtkPen.DOT_LINE)
    y_axis.SetMinimum(0.0)
    y_axis.SetMaximum(1.05 * y_hi if y_hi > 0 else 1.0)
    y_axis.SetBehavior(vtkAxis.FIXED)
    view.GetRenderWindow().SetOffScreenRendering(True)
    view.GetRenderWindow().Render()
    image = vtkWindowToImageFilter()
    image.SetInput(view.GetRenderWindow())
    image.Update()
    writer = vtkPNGWriter()
    writer.SetFileName(out)
    writer.SetInputConnection(image.GetOutputPort())
    writer.Write()


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        rows = [r for r in csv.DictReader(f) if r["status"] == "finished" and r["cpu"]]
    if not rows:
        sys.exit("%s has no finished run" % sys.argv[1])
    refs = {}
    for r in rows:
        if r["variant"] == "reference":
            refs.setdefault(r["family"], []).append(r)

    def dev(r):
        return max(abs(float(r["rate_dev"])), abs(float(r["res_dev"])))

    # One reference seed: no spread to draw.
    l1_spread = {f: max(float(r["l1"]) for r in rs) for f, rs in refs.items() if len(rs) > 1}
    dev_spread = {f: max(dev(r) for r in rs) for f, rs in refs.items() if len(rs) > 1}
    out = sys.argv[2]
    draw(rows, lambda r: float(r["l1"]), l1_spread.get,
         "Error against run time: L1 distance of the discharge curves", "L1 distance (% of the fill)", out)
    stem = out[:-4] if out.endswith(".png") else out
    draw(rows, dev, dev_spread.get, "Error against run time: rate and residual",
         "max(|rate deviation|, |residual deviation|) (%)", stem + "_dev.png", threshold=2.0)


if __name__ == "__main__":
    main()
