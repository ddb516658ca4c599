#!/usr/bin/env python3
"""Plan view of a pile-segment cell snapshot (the VTK files of `dembeam py-cell`), without ParaView.

usage: plot_vtu_slice.py PARTICLES.vtu [CONTACTS.vtu] -o OUT.png [--slab FRACTION]

Draws the grains cut by the mid-height plane of the cell (circles of their section radius)
and, when the contacts file is given, the force chains of every contact whose two centres lie
in the slab |z - z_mid| < FRACTION x height (default 0.06: about one grain layer), as lines
of width and shade proportional to the normal force (the seed's Fig. 6). Reads the ASCII
VTU written by dem/vtk_output.cpp (Points, radius; contacts: two points per line cell and
normal_force).
"""
import argparse
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection, PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402


def arrays(path):
    """name -> numpy array of every ascii DataArray (Points as 'Points')."""
    text = open(path).read()
    out = {}
    pts = re.search(r"<Points>\s*<DataArray[^>]*>(.*?)</DataArray>", text, re.S)
    if pts:
        out["Points"] = np.array(pts.group(1).split(), dtype=float).reshape(-1, 3)
    for m in re.finditer(r'<DataArray[^>]*Name="([^"]+)"[^>]*>(.*?)</DataArray>', text, re.S):
        out[m.group(1)] = np.array(m.group(2).split(), dtype=float)
    return out


def plot_slice(particles, contacts, out, slab=0.06):
    """Writes the plan view of one snapshot to `out` (contacts may be None)."""
    p = arrays(particles)
    x, r = p["Points"], p["radius"]
    z0, z1 = x[:, 2].min() - r.max(), x[:, 2].max() + r.max()
    zm = 0.5 * (z0 + z1)
    fig, ax = plt.subplots(figsize=(9, 6.5))
    cut = np.abs(x[:, 2] - zm) < r
    sec = np.sqrt(np.maximum(r[cut] ** 2 - (x[cut, 2] - zm) ** 2, 0.0))
    circles = [Circle((cx, cy), s) for (cx, cy), s in zip(x[cut, :2], sec)]
    ax.add_collection(PatchCollection(circles, facecolor="0.85", edgecolor="0.55", linewidth=0.2))
    title = f"{len(r)} grains; {cut.sum()} cut by the mid-height plane z = {zm:.3f} m"
    if contacts:
        c = arrays(contacts)
        pts, fn = c["Points"], c["normal_force"]
        conn = c["connectivity"].astype(int).reshape(-1, 2)
        ends = pts[conn]
        half = slab * (z1 - z0)
        keep = (np.abs(ends[:, 0, 2] - zm) < half) & (np.abs(ends[:, 1, 2] - zm) < half) & (fn > 0)
        f = fn[keep]
        fmax = np.percentile(f, 99.5) if f.size else 1.0
        w = 0.2 + 2.5 * np.clip(f / fmax, 0, 1)
        lc = LineCollection(ends[keep][:, :, :2], linewidths=w, colors=plt.cm.inferno_r(0.15 + 0.85 * np.clip(f / fmax, 0, 1)))
        ax.add_collection(lc)
        title += f"; {keep.sum()} contacts (mean F_n {f.mean():.1f} N, 99.5 % {fmax:.1f} N)"
    ax.set_xlim(x[:, 0].min() - r.max(), x[:, 0].max() + r.max())
    ax.set_ylim(x[:, 1].min() - r.max(), x[:, 1].max() + r.max())
    ax.set_aspect("equal")
    ax.set_xlabel("x (push direction) [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    fig.savefig(out, dpi=150)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("particles")
    ap.add_argument("contacts", nargs="?")
    ap.add_argument("-o", "--out", required=True)
    ap.add_argument("--slab", type=float, default=0.06)
    a = ap.parse_args()
    plot_slice(a.particles, a.contacts, a.out, a.slab)


if __name__ == "__main__":
    main()
