#!/usr/bin/python3
"""PNG snapshot of a deformed hvss scene from the .vtu files hvss-observe writes.

    render_snapshot.py --out scene.png [--title T] [--elev 25 --azim -60] FILE...

FILE is a .vtu (VTK XML UnstructuredGrid, ASCII or inline uncompressed base64) or a .pvd
collection, of which the last time step's datasets are drawn. Each object's surface is its
triangles if the file has any, else the boundary of its tetrahedra (faces used by exactly one).
Faces are shaded (two-sided Lambert) and coloured by the point vector "displacement" (|u| in mm)
when the file has it. Orthographic view, painter's algorithm (faces sorted by depth): exact for
the convex-ish organs here and needs nothing beyond Debian's python3-matplotlib (no GL).
hvss-observe --png runs this; it also works on any saved series, e.g. for reports.
"""

import argparse
import base64
import os
import struct
import sys
import xml.etree.ElementTree as ET

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

TETRA, TRIANGLE = 10, 5
DTYPES = {"Float32": "<f4", "Float64": "<f8", "Int8": "<i1", "UInt8": "<u1", "Int16": "<i2",
          "UInt16": "<u2", "Int32": "<i4", "UInt32": "<u4", "Int64": "<i8", "UInt64": "<u8"}


def fail(message):
    print(f"render_snapshot: {message}", file=sys.stderr)
    sys.exit(1)


def data_array(node, header, source):
    kind = node.get("type")
    if kind not in DTYPES:
        fail(f"{source}: DataArray '{node.get('Name')}' has unsupported type {kind}")
    fmt = node.get("format", "ascii")
    text = node.text or ""
    if fmt == "ascii":
        return np.array(text.split(), dtype=np.float64 if kind.startswith("Float") else np.int64)
    if fmt != "binary":
        fail(f"{source}: DataArray format '{fmt}' is not supported (ascii or inline binary)")
    raw = base64.b64decode("".join(text.split()))
    size = struct.unpack("<Q" if header == "UInt64" else "<I", raw[: 8 if header == "UInt64" else 4])[0]
    start = 8 if header == "UInt64" else 4
    return np.frombuffer(raw[start:start + size], dtype=DTYPES[kind]).astype(np.float64)


def read_vtu(path):
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as e:
        fail(f"{path}: {e}")
    if root.get("type") != "UnstructuredGrid" or root.get("compressor"):
        fail(f"{path}: not an uncompressed VTK UnstructuredGrid")
    header = root.get("header_type", "UInt32")
    piece = root.find("UnstructuredGrid/Piece")
    if piece is None:
        fail(f"{path}: no <Piece>")
    points = data_array(piece.find("Points/DataArray"), header, path).reshape(-1, 3)
    cells = {a.get("Name"): data_array(a, header, path).astype(np.int64)
             for a in piece.findall("Cells/DataArray")}
    if not {"connectivity", "offsets", "types"} <= cells.keys():
        fail(f"{path}: <Cells> needs connectivity, offsets and types")
    disp = None
    for a in piece.findall("PointData/DataArray"):
        if a.get("Name") == "displacement":
            disp = data_array(a, header, path).reshape(-1, 3)
    conn, offsets, types = cells["connectivity"], cells["offsets"], cells["types"]
    starts = np.concatenate(([0], offsets[:-1]))
    tris = [conn[s:s + 3] for s, t in zip(starts, types) if t == TRIANGLE]
    tets = [conn[s:s + 4] for s, t in zip(starts, types) if t == TETRA]
    if tris:
        faces = np.array(tris)
    elif tets:
        faces = boundary_faces(np.array(tets))
    else:
        fail(f"{path}: no triangles or tetrahedra")
    return points, faces, disp


def boundary_faces(tets):
    """Faces used by exactly one tetrahedron."""
    faces = np.concatenate([tets[:, [0, 1, 2]], tets[:, [0, 1, 3]], tets[:, [0, 2, 3]],
                            tets[:, [1, 2, 3]]])
    key = np.sort(faces, axis=1)
    _, index, counts = np.unique(key, axis=0, return_index=True, return_counts=True)
    return faces[index[counts == 1]]


def pvd_last_step(path):
    try:
        root = ET.parse(path).getroot()
    except (ET.ParseError, OSError) as e:
        fail(f"{path}: {e}")
    sets = root.findall("Collection/DataSet")
    if not sets:
        fail(f"{path}: empty collection")
    last = max(float(d.get("timestep", 0)) for d in sets)
    base = os.path.dirname(path)
    return [os.path.join(base, d.get("file")) for d in sets if float(d.get("timestep", 0)) == last]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="+", help=".vtu files or one .pvd")
    ap.add_argument("--out", required=True, help="PNG to write")
    ap.add_argument("--title", default="")
    ap.add_argument("--elev", type=float, default=25.0, help="view elevation, degrees")
    ap.add_argument("--azim", type=float, default=-60.0, help="view azimuth, degrees")
    ap.add_argument("--size", type=float, nargs=2, default=(7.0, 5.5), help="inches")
    ap.add_argument("--dpi", type=int, default=120)
    args = ap.parse_args()

    files = []
    for f in args.files:
        files += pvd_last_step(f) if f.endswith(".pvd") else [f]
    objects = [read_vtu(f) for f in files]

    el, az = np.radians(args.elev), np.radians(args.azim)
    view = np.array([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)])
    right = np.array([-np.sin(az), np.cos(az), 0.0])
    up = np.cross(view, right)
    light = view * 0.8 + up * 0.6
    light /= np.linalg.norm(light)

    polys, depths, shade, values = [], [], [], []
    for points, faces, disp in objects:
        p = points * 1e3  # mm
        tri = p[faces]
        n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-30)
        polys.append(np.stack([tri @ right, tri @ up], axis=-1))
        depths.append(tri.mean(axis=1) @ view)
        shade.append(0.35 + 0.65 * np.abs(n @ light))
        mag = np.zeros(len(points)) if disp is None else np.linalg.norm(disp, axis=1) * 1e3
        values.append(mag[faces].mean(axis=1))
    polys, depths = np.concatenate(polys), np.concatenate(depths)
    shade, values = np.concatenate(shade), np.concatenate(values)
    order = np.argsort(depths)  # far first
    vmax = max(float(values.max()), 1e-3)
    cmap = plt.get_cmap("viridis")
    rgb = cmap(values / vmax)[:, :3] * shade[:, None]

    fig, ax = plt.subplots(figsize=args.size, dpi=args.dpi)
    # Edges in the face colour: no antialiasing seams between neighbouring faces.
    ax.add_collection(PolyCollection(polys[order], facecolors=rgb[order], edgecolors=rgb[order],
                                     linewidths=0.3))
    xy = polys.reshape(-1, 2)
    pad = 0.05 * (xy.max(axis=0) - xy.min(axis=0)).max()
    ax.set_xlim(xy[:, 0].min() - pad, xy[:, 0].max() + pad)
    ax.set_ylim(xy[:, 1].min() - pad, xy[:, 1].max() + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("mm (view right)")
    ax.set_ylabel("mm (view up)")
    mappable = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(0, vmax))
    fig.colorbar(mappable, ax=ax, label="|displacement| (mm)", shrink=0.6)
    ax.set_title(args.title or os.path.basename(files[0]), fontsize=10)
    fig.tight_layout()
    fig.savefig(args.out)
    print(f"render_snapshot: {args.out} ({len(files)} objects, {len(order)} faces, "
          f"max |u| {vmax:.3f} mm)")


if __name__ == "__main__":
    main()
