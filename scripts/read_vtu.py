#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Reads a discsim snapshot back with VTK's own XML readers and prints what VTK saw, as JSON.

    /usr/bin/python3 scripts/read_vtu.py FILE.vtu [--values]
    /usr/bin/python3 scripts/read_vtu.py FILE.pvd

.vtu: {"points": N, "cells": M, "cell_types": [...], "field_data": {name: [values]},
       "point_data": [{"name", "type", "components", "tuples", "first", "sum"}, ...],
       "bounds": [xmin, xmax, ymin, ymax, zmin, zmax]}; with --values also "positions" (N x 3)
       and each array's "values" (flat, tuple-major).
.pvd: {"timesteps": [t0, t1, ...], "files": [...], "datasets": K, "points": [N per dataset]}
      (each referenced .vtu read by VTK)

Uses Debian's python3-vtk9 (hence /usr/bin/python3, not a pyenv python). Exit code 3 when VTK
cannot be imported, 1 when the file cannot be read.
"""
import json
import os
import sys


def fail(message, code=1):
    print("read_vtu.py: " + message, file=sys.stderr)
    sys.exit(code)


try:
    from vtkmodules.util.misc import calldata_type
    from vtkmodules.util.vtkConstants import VTK_STRING
    from vtkmodules.vtkCommonCore import vtkCommand
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader
except ImportError as error:
    fail(f"cannot import VTK's Python bindings with {sys.executable} ({error}); "
         "install python3-vtk9 (scripts/install-deps.sh) and run with /usr/bin/python3", 3)


def catch_errors(algorithm):
    """The list the algorithm's error messages will be appended to (VTK reports them as events,
    not exceptions)."""
    messages = []

    @calldata_type(VTK_STRING)
    def on_error(_caller, _event, message):
        messages.append(str(message).strip())

    algorithm.AddObserver(vtkCommand.ErrorEvent, on_error)
    return messages


def array_values(array):
    n = array.GetNumberOfTuples() * array.GetNumberOfComponents()
    return [array.GetValue(k) for k in range(n)]


def read_vtu(path, with_values):
    if not os.path.isfile(path):
        fail(f"no such file: {path}")
    reader = vtkXMLUnstructuredGridReader()
    errors = catch_errors(reader)
    reader.SetFileName(path)
    reader.Update()
    grid = reader.GetOutput()
    if errors or reader.GetErrorCode() != 0 or grid is None:
        fail(f"VTK could not read {path}: {' | '.join(errors) or 'unknown error'}")
    result = {
        "file": path,
        "points": grid.GetNumberOfPoints(),
        "cells": grid.GetNumberOfCells(),
        "cell_types": sorted({grid.GetCellType(k) for k in range(grid.GetNumberOfCells())}),
        "bounds": list(grid.GetBounds()) if grid.GetNumberOfPoints() else [],
        "field_data": {},
        "point_data": [],
    }
    fd = grid.GetFieldData()
    for k in range(fd.GetNumberOfArrays()):
        array = fd.GetAbstractArray(k)
        result["field_data"][array.GetName()] = array_values(array)
    pd = grid.GetPointData()
    for k in range(pd.GetNumberOfArrays()):
        array = pd.GetAbstractArray(k)
        values = array_values(array)
        ncomp = array.GetNumberOfComponents()
        entry = {
            "name": array.GetName(),
            "type": array.GetDataTypeAsString(),
            "components": ncomp,
            "tuples": array.GetNumberOfTuples(),
            "first": values[:ncomp],
            "sum": float(sum(values)),
        }
        if with_values:
            entry["values"] = values
        result["point_data"].append(entry)
    if with_values:
        points = grid.GetPoints()
        result["positions"] = ([list(points.GetPoint(k)) for k in range(grid.GetNumberOfPoints())]
                               if points is not None else [])
    return result


def read_pvd(path):
    """A ParaView collection: its DataSet entries (VTK 9.1 has no collection reader outside
    ParaView, so the .pvd's XML is parsed here) and each referenced .vtu read by VTK."""
    import xml.etree.ElementTree as ElementTree

    try:
        root = ElementTree.parse(path).getroot()
    except (OSError, ElementTree.ParseError) as error:
        fail(f"cannot parse {path}: {error}")
    if root.tag != "VTKFile" or root.get("type") != "Collection":
        fail(f"{path} is not a VTKFile of type Collection")
    times, files, points = [], [], []
    for entry in root.iter("DataSet"):
        times.append(float(entry.get("timestep")))
        files.append(entry.get("file"))
        vtu = os.path.join(os.path.dirname(path), entry.get("file"))
        points.append(read_vtu(vtu, False)["points"])
    return {"file": path, "timesteps": times, "files": files, "datasets": len(times),
            "points": points}


def main(argv):
    args = [a for a in argv[1:] if not a.startswith("--")]
    if len(args) != 1:
        fail("usage: read_vtu.py FILE.vtu|FILE.pvd [--values]", 2)
    path = args[0]
    result = read_pvd(path) if path.endswith(".pvd") else read_vtu(path, "--values" in argv)
    print(json.dumps(result))


if __name__ == "__main__":
    main(sys.argv)
