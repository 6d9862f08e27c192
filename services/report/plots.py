#!/usr/bin/env python3
"""Renders the demo report's pictures from report.json and the PCD files beside it.

usage: plots.py DIR      (DIR holds report.json, assembled-NNNN.pcd, conditioned-NNNN.pcd,
                          interpolation.csv written by pitsense-report)
Writes DIR/heights.png, compression.png, interpolation.png, latency.png, live_latency.png, cloud.png.
Only matplotlib and numpy (Debian python3-matplotlib, python3-numpy)."""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

TYPES = {("F", 4): "<f4", ("F", 8): "<f8", ("U", 1): "u1", ("U", 2): "<u2", ("U", 4): "<u4",
         ("I", 1): "i1", ("I", 2): "<i2", ("I", 4): "<i4"}


def read_pcd(path):
    """Binary PCD (as pitsense-recorder writes it) -> dict of numpy arrays."""
    with open(path, "rb") as f:
        header = {}
        while True:
            line = f.readline().decode("ascii").strip()
            if not line or line.startswith("#"):
                continue
            key, _, rest = line.partition(" ")
            header[key] = rest.split()
            if key == "DATA":
                break
        if header["DATA"][0] != "binary":
            raise ValueError(f"{path}: only binary PCD is rendered")
        names, sizes, types = header["FIELDS"], header["SIZE"], header["TYPE"]
        counts = header.get("COUNT", ["1"] * len(names))
        dtype = []
        for n, s, t, c in zip(names, sizes, types, counts):
            if n == "_":
                dtype.append((f"pad{len(dtype)}", f"V{int(s) * int(c)}"))
            else:
                dtype.append((n, TYPES[(t, int(s))]))
        points = int(header["POINTS"][0])
        data = np.frombuffer(f.read(), dtype=np.dtype(dtype), count=points)
    return data


def last(pattern, d):
    files = sorted(x for x in os.listdir(d) if x.startswith(pattern) and x.endswith(".pcd"))
    return os.path.join(d, files[-1]) if files else None


def heights_plot(rep, d):
    objs = rep.get("objects", [])
    if not objs:
        return
    names = [o["name"] for o in objs]
    x = np.arange(len(names))
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    a1.bar(x - 0.27, [o["true_m"] for o in objs], 0.27, label="true")
    a1.bar(x, [o.get("raw_measured_m") or 0 for o in objs], 0.27, label="raw")
    a1.bar(x + 0.27, [o.get("measured_m") or 0 for o in objs], 0.27, label="conditioned")
    a1.set_xticks(x, names, rotation=30)
    a1.set_ylabel("height [m]")
    a1.legend()
    a1.set_title("Object heights (paper Table 1)")
    a2.axhline(0, color="k", lw=0.8)
    a2.plot(x, [o.get("raw_error_mm") or 0 for o in objs], "o", label="raw")
    a2.plot(x, [o.get("error_mm") or 0 for o in objs], "s", label="conditioned")
    night = rep.get("night", {}).get("objects")
    if night:
        a2.plot(x, [o.get("error_mm") or 0 for o in night], "^", label="conditioned, night")
    for lim in (-50, 50):
        a2.axhline(lim, color="r", ls="--", lw=0.8)
    a2.set_xticks(x, names, rotation=30)
    a2.set_ylabel("error [mm]")
    a2.set_title("Height error (paper Fig. 10; red: paper's 50 mm)")
    a2.legend()
    fig.tight_layout()
    fig.savefig(os.path.join(d, "heights.png"), dpi=110)
    plt.close(fig)


def compression_plot(rep, d):
    comp = rep.get("compression", [])
    if not comp:
        return
    fig, a1 = plt.subplots(figsize=(5.5, 3.8))
    v = [c["voxel_m"] * 1000 for c in comp]
    a1.plot(v, [100 * c["ratio"] for c in comp], "o-", label="kept [%]")
    a1.set_xlabel("voxel side [mm]")
    a1.set_ylabel("compression ratio (kept points) [%]")
    if "max_abs_error_mm" in comp[0]:
        a2 = a1.twinx()
        a2.plot(v, [c["max_abs_error_mm"] for c in comp], "s--", color="C1", label="max |height error|")
        a2.set_ylabel("max |height error| [mm]", color="C1")
    a1.set_title("Voxel compression (paper Fig. 9)")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "compression.png"), dpi=110)
    plt.close(fig)


def interpolation_plot(d):
    path = os.path.join(d, "interpolation.csv")
    if not os.path.exists(path):
        return
    data = np.genfromtxt(path, delimiter=",", names=True)
    if data.size == 0:
        return
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    a1.plot(data["t_s"], data["true_yaw_deg"], lw=1, label="true yaw")
    a1.set_ylabel("yaw [deg]")
    a1.set_title("Swing yaw and its Lagrange-3 interpolation error at frame times (paper Fig. 4)")
    for name in data.dtype.names:
        if name.startswith("err_"):
            a2.plot(data["t_s"], data[name], lw=0.8, label=name[4:])
    a2.set_xlabel("time [s]")
    a2.set_ylabel("yaw error [deg]")
    a2.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "interpolation.png"), dpi=110)
    plt.close(fig)


def latency_plot(d):
    path = os.path.join(d, "latency.csv")
    if not os.path.exists(path):
        return
    data = np.atleast_1d(np.genfromtxt(path, delimiter=",", names=True))
    if data.size == 0:
        return
    fig, ax = plt.subplots(figsize=(6, 3.5))
    cols = [n for n in data.dtype.names if n != "sweep"]
    bottom = np.zeros(data.size)
    for c in cols:
        ax.bar(data["sweep"], data[c], bottom=bottom, label=c)
        bottom += np.nan_to_num(data[c])
    ax.set_xlabel("sweep")
    ax.set_ylabel("ms")
    ax.set_title("Latency: last frame in -> conditioned cloud out")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "latency.png"), dpi=110)
    plt.close(fig)


def live_latency_plot(d):
    path = os.path.join(d, "live_latency.csv")
    if not os.path.exists(path):
        return
    data = np.atleast_1d(np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding=None))
    if data.size == 0:
        return
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for lidar in sorted(set(data["lidar"])):
        m = data["lidar"] == lidar
        ax.plot(data["t_s"][m], data["latency_ms"][m], ".", ms=2, label=str(lidar))
    ax.axhline(100, color="k", lw=0.8, ls="--", label="target 100 ms")
    ax.set_xlabel("time since the first frame [s]")
    ax.set_ylabel("ms")
    ax.set_title("Live cloud: frame in -> in a live cloud")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(d, "live_latency.png"), dpi=110)
    plt.close(fig)


def cloud_plot(rep, d):
    idx = rep.get("reported_sweep")
    if idx is not None:
        raw = os.path.join(d, f"assembled-{idx:04d}.pcd")
        cond = os.path.join(d, f"conditioned-{idx:04d}.pcd")
    else:
        raw, cond = last("assembled-", d), last("conditioned-", d)
    if not raw or not cond:
        return
    fig, axes = plt.subplots(2, 2, figsize=(12, 8))
    for col, (title, path) in enumerate((("raw (assembled)", raw), ("conditioned", cond))):
        p = read_pcd(path)
        x, y, z = p["x"], p["y"], p["z"]
        step = max(1, len(x) // 150000)
        sc = axes[0][col].scatter(x[::step], y[::step], c=z[::step], s=0.2, cmap="viridis",
                                  vmin=np.percentile(z, 1), vmax=np.percentile(z, 99.5))
        axes[0][col].set_aspect("equal")
        axes[0][col].set_title(f"{title}: top-down, {len(x)} points")
        axes[0][col].set_xlabel("east [m]")
        axes[0][col].set_ylabel("north [m]")
        r = np.hypot(x, y)
        axes[1][col].scatter(r[::step], z[::step], c=z[::step], s=0.2, cmap="viridis",
                             vmin=np.percentile(z, 1), vmax=np.percentile(z, 99.5))
        axes[1][col].set_title(f"{title}: side (range from swing axis)")
        axes[1][col].set_xlabel("range [m]")
        axes[1][col].set_ylabel("z [m]")
        axes[1][col].set_xlim(0, 30)
        fig.colorbar(sc, ax=axes[0][col], label="z [m]")
    fig.tight_layout()
    fig.savefig(os.path.join(d, "cloud.png"), dpi=100)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    d = sys.argv[1]
    with open(os.path.join(d, "report.json")) as f:
        rep = json.load(f)
    heights_plot(rep, d)
    compression_plot(rep, d)
    interpolation_plot(d)
    latency_plot(d)
    live_latency_plot(d)
    cloud_plot(rep, d)
    return 0


if __name__ == "__main__":
    sys.exit(main())
