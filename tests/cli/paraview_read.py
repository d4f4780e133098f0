"""Run by ParaView's own Python (Debian's pvpython): opens each file given on the command line with
the reader ParaView picks for it, as a user's File > Open does, and prints what it read as JSON:
the reader, point and cell counts, bounds, point arrays and, for surfaces, the area that
ParaView's Integrate Variables filter finds. tests/cli/exports_check.py compares it with the
run's summary and with meshio.

Usage: pvpython paraview_read.py FILE...
"""
import json
import sys

from paraview import servermanager
from paraview.simple import IntegrateVariables, OpenDataFile

out = {}
for path in sys.argv[1:]:
    reader = OpenDataFile(path)
    if reader is None:
        out[path] = None
        continue
    reader.UpdatePipeline()
    info = reader.GetDataInformation()
    row = {
        "reader": reader.GetXMLName(),
        "class": servermanager.Fetch(reader).GetClassName(),
        "points": info.GetNumberOfPoints(),
        "cells": info.GetNumberOfCells(),
        "bounds": list(info.GetBounds()),
        "point_arrays": [reader.PointData.GetArray(i).GetName()
                         for i in range(len(reader.PointData))],
    }
    if path.endswith((".stl", ".obj", ".ply", ".glb")):
        integral = IntegrateVariables(Input=reader)
        integral.UpdatePipeline()
        area = servermanager.Fetch(integral).GetCellData().GetArray("Area")
        row["area"] = area.GetValue(0) if area is not None else None
    out[path] = row
print(json.dumps(out))
