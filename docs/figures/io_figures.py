"""The pictures of docs/io.md: the frames, the angular layout, and the worked example.

Run from the repository root: ``python docs/figures/io_figures.py`` (writes
``docs/figures/io-*.png`` atomically; the worked example's bag and outputs go to a temporary
folder, its commands are the ones docs/io.md shows).
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from afford._files import atomic_savefig, atomic_write_bytes
from afford.geometry import SCANNER_TO_ROBOT, ScannerSpec, angles_deg, points, valid_mask
from afford.sensors.frames import FieldOfView, SensorPose, fov_mask, pixel_angles_deg

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "docs" / "figures"
SPEC = ScannerSpec()


def frames_figure() -> Figure:
    """Side and top views: the robot frame, the scanner's body frame and scanner frame, a
    lidar at a pose, a depth camera's body and optical frames."""
    figure = Figure(figsize=(11, 4.6))
    FigureCanvasAgg(figure)
    scanner_origin = np.array([0.14, 0.0, 0.40])
    # Poses on the robot, as --sensor-pose gives them (x, y, z in the robot frame).
    lidar = SensorPose(x_m=0.25, y_m=0.0, z_m=0.55, pitch_rad=0.2)
    camera = SensorPose(x_m=0.30, y_m=-0.05, z_m=0.30, yaw_rad=-0.35, pitch_rad=0.25)
    optical = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])  # columns: x, y, z
    frames = [
        ("robot (REP-103)", np.zeros(3), np.eye(3), "0.2", ("x", "y", "z")),
        ("scanner body", scanner_origin, np.eye(3), "tab:blue", ("x", "y", "z")),
        (
            "scanner frame (geometry)",
            scanner_origin,
            SCANNER_TO_ROBOT,
            "tab:purple",
            ("xs", "ys", "zs"),
        ),
        ("lidar (sensor frame)", lidar.translation_m, lidar.rotation, "tab:green", ("x", "y", "z")),
        ("camera body", camera.translation_m, camera.rotation, "tab:orange", ("x", "y", "z")),
        (
            "camera optical",
            camera.translation_m,
            camera.rotation @ optical,
            "tab:red",
            ("xo", "yo", "zo"),
        ),
    ]
    views = [
        ("side view (x forward, z up)", (0, 2), "x (m)", "z (m)"),
        ("top view (x forward, y left)", (0, 1), "x (m)", "y (m)"),
    ]
    for k, (title, (i, j), xlabel, ylabel) in enumerate(views):
        ax = figure.add_subplot(1, 2, k + 1)
        ax.add_patch(_body_patch(i, j))
        for _, origin, rotation, colour, labels in frames:
            for axis in range(3):
                d = rotation[:, axis] * 0.12
                if abs(d[i]) + abs(d[j]) < 1e-6:
                    # Along the page's normal: out of it (a dot) or into it (a cross). The
                    # side view looks along +y (into the page), the top view down -z.
                    normal = 3 - i - j
                    towards = d[normal] < 0 if normal == 1 else d[normal] > 0
                    ax.plot(
                        origin[i],
                        origin[j],
                        marker="o" if towards else "X",
                        mfc="none" if towards else colour,
                        color=colour,
                        ms=7,
                    )
                    continue
                ax.annotate(
                    "",
                    xy=(origin[i] + d[i], origin[j] + d[j]),
                    xytext=(origin[i], origin[j]),
                    arrowprops={"arrowstyle": "-|>", "color": colour, "lw": 1.5},
                )
                ax.text(
                    origin[i] + 1.15 * d[i],
                    origin[j] + 1.15 * d[j],
                    labels[axis],
                    color=colour,
                    fontsize=7,
                )
        handles = [ax.plot([], [], color=c, lw=2, label=n)[0] for n, _, _, c, _ in frames]
        if k == 0:
            ax.legend(handles=handles, fontsize=7, loc="lower right")
        ax.set_aspect("equal")
        ax.set_xlim(-0.35, 0.75)
        ax.set_ylim(-0.1 if j == 2 else -0.4, 0.8 if j == 2 else 0.4)
        ax.set_title(title + ": o an axis out of the page, x into it", fontsize=9)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    figure.suptitle(
        "Frames: --sensor-pose is the sensor's pose in the robot frame; "
        "points are taken in the sensor frame",
        fontsize=9,
    )
    figure.tight_layout()
    return figure


def _body_patch(i: int, j: int):
    from matplotlib.patches import Rectangle

    if j == 2:  # side: chassis and housing
        return Rectangle((-0.25, 0.05), 0.5, 0.25, color="0.9", zorder=0)
    return Rectangle((-0.25, -0.2), 0.5, 0.4, color="0.9", zorder=0)


def layout_figure() -> Figure:
    """The range image's angles (columns alpha, rows beta), and the same pixels' azimuth and
    elevation in the sensor frame with two sensors' coverage."""
    figure = Figure(figsize=(11, 4.4))
    FigureCanvasAgg(figure)
    alpha, beta = angles_deg(SPEC)
    az, el = pixel_angles_deg(SPEC)
    ax = figure.add_subplot(1, 3, 1)
    ax.imshow(np.broadcast_to(alpha, SPEC.image_shape), cmap="twilight", extent=(0, 360, 360, 0))
    c = ax.contour(
        np.broadcast_to(beta[:, None], SPEC.image_shape),
        levels=[-60, -30, 0, 30, 60],
        colors="k",
        linewidths=0.7,
    )
    ax.clabel(c, fmt="beta %g", fontsize=6)
    for heading in (-60, -40, -20, 0, 20, 40, 60):
        col = (180 - (90 + heading)) / 180 * 360
        ax.axvline(col, color="w", lw=0.6, ls=":")
        ax.text(col, 372, f"{heading:+d}", ha="center", fontsize=6)
    ax.set_title(
        "image: columns alpha 180 (left) .. 0 (right),\nrows beta +82.8 (top) .. -82.8", fontsize=8
    )
    ax.set_xlabel("column (behaviour headings below, deg)")
    ax.set_ylabel("row")
    ax = figure.add_subplot(1, 3, 2)
    c1 = ax.contour(az, levels=np.arange(-80, 81, 20), colors="tab:blue", linewidths=0.7)
    ax.clabel(c1, fmt="az %g", fontsize=6)
    c2 = ax.contour(el, levels=np.arange(-80, 81, 20), colors="tab:red", linewidths=0.7)
    ax.clabel(c2, fmt="el %g", fontsize=6)
    ax.invert_yaxis()
    ax.set_aspect("equal")
    ax.set_title(
        "the same pixels: azimuth (blue) and\nelevation (red) in the sensor frame", fontsize=8
    )
    ax = figure.add_subplot(1, 3, 3)
    lidar = fov_mask(FieldOfView(elevation_deg=(-15.0, 15.0)), SPEC)
    camera = fov_mask(
        FieldOfView(azimuth_deg=(-35.0, 35.0), elevation_deg=(-25.0, 25.0)),
        SPEC,
        SensorPose(pitch_rad=0.35),
    )
    shown = np.zeros(SPEC.image_shape + (3,))
    shown[lidar] += [0.2, 0.6, 0.2]
    shown[camera] += [0.8, 0.3, 0.0]
    ax.imshow(np.clip(shown + 0.1, 0, 1))
    ax.set_title(
        "coverage: a 360 deg lidar of +-15 deg (green),\n"
        "a 70 x 50 deg camera pitched 20 deg down (orange)",
        fontsize=8,
    )
    figure.tight_layout()
    return figure


def worked_example(folder: Path) -> list[tuple[str, Path]]:
    """A bag of a simulated scan's points, and ``afford predict`` on it, as docs/io.md shows."""
    sys.path.insert(0, str(ROOT / "tests" / "io"))
    from _bag_writers import write_cloud_bag

    from afford.sim import sample_scene
    from afford.sim.scanner import scan
    from afford.sim.world import World

    image = scan(World(sample_scene("clutter", seed=3)), seed=1)
    cloud = points(image, SPEC)[valid_mask(image, SPEC)] @ SCANNER_TO_ROBOT.T
    band = np.abs(np.degrees(np.arcsin(cloud[:, 2] / np.linalg.norm(cloud, axis=1)))) < 15
    write_cloud_bag(folder / "run", [cloud.astype(np.float32)], storage="mcap")
    write_cloud_bag(folder / "band", [cloud[band].astype(np.float32)], storage="mcap")
    model = ROOT / "tests" / "fixtures" / "v020" / "model20.npz"
    commands = [
        [
            "predict",
            model,
            folder / "run",
            "--fov",
            "-90,90,-90,90",
            "--out",
            folder / "p.jsonl",
            "--png",
            folder / "run_png",
        ],
        [
            "predict",
            model,
            folder / "band",
            "--out",
            folder / "q.jsonl",
            "--png",
            folder / "band_png",
        ],
    ]
    for argv in commands:
        subprocess.run([sys.executable, "-m", "afford", *map(str, argv)], check=True)
    return [
        ("io-example-full.png", next((folder / "run_png").glob("*.png"))),
        ("io-example-band.png", next((folder / "band_png").glob("*.png"))),
    ]


def main() -> None:
    atomic_savefig(OUT / "io-frames.png", frames_figure(), dpi=110, bbox_inches="tight")
    atomic_savefig(OUT / "io-layout.png", layout_figure(), dpi=110, bbox_inches="tight")
    folder = Path(tempfile.mkdtemp(prefix="afford-io-figures-"))
    try:
        for name, picture in worked_example(folder):
            atomic_write_bytes(OUT / name, picture.read_bytes())
        for name in ("p.jsonl", "q.jsonl"):
            print(name, (folder / name).read_text())
    finally:
        shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
