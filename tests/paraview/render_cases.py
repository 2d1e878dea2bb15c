"""The render cases of render_check.py in one pvbatch process (ParaView starts once, not once per case):
each script of postproc/paraview runs as it does from the command line (runpy, its own sys.argv), and
the macro runs as the GUI runs one (polydem_view.py executed with __file__ set while a run's run.pvd is
open and selected). Writes RESULTS.json: {case: exit code}.

    pvbatch render_cases.py SCRIPTS_DIR RESULTS.json CASE ARGS... [-- CASE ARGS...]...
"""

import json
import os
import runpy
import sys
import time

from paraview import simple


def run_script(path, arguments):
    saved = sys.argv
    sys.argv = [path] + arguments
    try:
        runpy.run_path(path, run_name="__main__")
        return 0
    except SystemExit as stop:
        return stop.code if isinstance(stop.code, int) else 1
    finally:
        sys.argv = saved


def run_macro(macro, run_dir, out):
    reader = simple.OpenDataFile(os.path.join(run_dir, "run.pvd"))
    simple.SetActiveSource(reader)
    view = simple.CreateRenderView()
    view.ViewSize = [400, 450]
    simple.SetActiveView(view)
    simple.Show(reader, view)
    with open(macro) as stream:
        code = compile(stream.read(), macro, "exec")
    exec(code, {"__name__": "__main__", "__file__": macro})
    simple.SaveScreenshot(out, view, ImageResolution=[400, 450])
    return 0


def main():
    scripts, results_file = sys.argv[1:3]
    words, cases, current = sys.argv[3:], [], None
    for word in words:
        if word == "--":
            current = None
        elif current is None:
            current = [word]
            cases.append(current)
        else:
            current.append(word)
    results = {}
    for name, script, *arguments in cases:
        start = time.time()
        if script == "macro":
            results[name] = run_macro(os.path.join(scripts, "polydem_view.py"), *arguments)
        else:
            results[name] = run_script(os.path.join(scripts, script), arguments)
        print("case %s: exit %d (%.1f s)" % (name, results[name], time.time() - start), flush=True)
    with open(results_file, "w") as stream:
        json.dump(results, stream)


main()
