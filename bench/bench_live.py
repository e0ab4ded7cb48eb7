"""Benchmark of ``afford live`` (issue 29): a 10 Hz stream of 120,000-point clouds on loopback.

Run: ``python bench/bench_live.py [--model PATH] [--points 120000] [--hz 10] [--seconds 30]``

Three processes, as on a robot: a publisher plays the lidar (``sensor_msgs/msg/PointCloud2``,
float32 x, y, z, intensity, 16 bytes a point: ~1.9 MB a cloud, sensor-data QoS), ``afford live``
answers, and this script listens to the answers. The clouds are the three KITTI HDL-64E frames
of tests/data/real (decimated 8x there) brought back to about KITTI's density by eight copies
turned 1/8 of the decimation's 0.7 deg azimuth gap apart. Each cloud's header stamp is the
moment it was sent, so the listener measures the whole way (send to answer received) beside
the node's own receive-to-publish latency (its ``--json`` summary).

Without ``--model`` an HDL-64E model is learned first (48 ``simple`` episodes, as the tests'
real-data model; ~30 s, in a temporary folder). Everything stays on 127.0.0.1
(``afford.live.names.loopback_config``) in domain 199.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
KITTI = ROOT / "tests" / "data" / "real" / "kitti_hdl64_ros2"
DOMAIN = 199
TOPIC = "/bench/velodyne_points"
PREFIX = "/bench/afford"


def dense_kitti(points: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """The KITTI frames, each as ``points`` points (x, y, z) and their intensities."""
    from afford.io.bags import iter_sensor_messages

    frames = []
    for message in iter_sensor_messages(KITTI):
        xyz = message.points
        copies = []
        for k in range(8):
            a = np.radians(k * 0.7 / 8)
            turn = np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0], [0, 0, 1]])
            copies.append(xyz @ turn.T)
        dense = np.concatenate(copies)
        dense = dense[np.resize(np.arange(dense.shape[0]), points)]
        frames.append((dense, np.full(points, 0.5, np.float32)))
    return frames


def publish(args: argparse.Namespace) -> None:
    """The lidar: ``--hz`` clouds a second for ``--seconds``, once the node has subscribed."""
    from afford.live import messages
    from afford.live.node import Participant, wait_for_match
    from afford.live.samples import pointcloud2

    frames = dense_kitti(args.points)
    with Participant(DOMAIN) as participant:
        writer = participant.writer(TOPIC, messages.PointCloud2, sensor=True)
        if not wait_for_match(writer, 120):
            sys.exit("publisher: afford live never subscribed")
        time.sleep(1.0)  # the node's answers' writers matched by the listener too
        n = int(args.seconds * args.hz)
        started, write_ms = time.perf_counter(), []
        for k in range(n):
            target = started + k / args.hz
            while time.perf_counter() < target:
                time.sleep(0.0005)
            points, intensity = frames[k % len(frames)]
            cloud = pointcloud2(
                points, stamp_ns=time.time_ns(), frame_id="velo_link", intensity=intensity
            )
            t0 = time.perf_counter()
            writer.write(cloud)
            write_ms.append(1e3 * (time.perf_counter() - t0))
        print(json.dumps({"published": n, "write_ms_median": float(np.median(write_ms))}))
        time.sleep(1.0)


def learned_model(folder: Path) -> Path:
    """An HDL-64E model of 48 simple episodes (as tests/io/test_sensor_real.py learns one)."""
    from afford.cli import main as afford

    data, model = folder / "hdl64.zarr", folder / "hdl64.model"
    argv = ["explore", "--sampler", "simple", "--sensor", "hdl64", "--episodes", "48"]
    assert afford([*argv, "--out", str(data), "--seed", "0"]) == 0
    assert afford(["learn", str(data), "--out", str(model)]) == 0
    return model


def percentiles(values: list[float]) -> dict[str, float | None]:
    if not values:
        return {"median": None, "p95": None, "max": None}
    return {
        "median": round(float(np.median(values)), 1),
        "p95": round(float(np.percentile(values, 95)), 1),
        "max": round(float(np.max(values)), 1),
    }


def run(args: argparse.Namespace, model: Path) -> dict:
    from afford.live import messages
    from afford.live.node import Participant

    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    node = subprocess.Popen(
        [sys.executable, "-m", "afford", "live", str(model), "--topic", TOPIC, "--prefix"]
        + [PREFIX, "--domain-id", str(DOMAIN), "--quiet", "--json"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    publisher = subprocess.Popen(
        [sys.executable, __file__, "--publisher", "--points", str(args.points)]
        + ["--hz", str(args.hz), "--seconds", str(args.seconds)],
        stdout=subprocess.PIPE,
        text=True,
        env=env,
    )
    whole_way, stamps = [], []
    with Participant(DOMAIN) as participant:
        reader = participant.reader(f"{PREFIX}/affordances", messages.String)
        while publisher.poll() is None:
            for sample in reader.take(N=32):
                if hasattr(sample, "data"):
                    stamp = json.loads(sample.data)["stamp_ns"]
                    whole_way.append((time.time_ns() - stamp) / 1e6)
                    stamps.append(stamp)
            time.sleep(0.002)
    node.send_signal(signal.SIGINT)
    out, err = node.communicate(timeout=60)
    published = json.loads(publisher.stdout.read())
    summary = json.loads(out) if out.strip() else {"error": err[-2000:]}
    half = len(whole_way) // 2
    return {
        "model": str(model),
        "points": args.points,
        "hz": args.hz,
        "published": published["published"],
        "publisher_write_ms_median": round(published["write_ms_median"], 1),
        "answered": summary.get("n_answered"),
        "received_answers": len(whole_way),
        "dropped": published["published"] - len(set(stamps)),
        "node_receive_to_publish_ms": summary.get("latency_ms"),
        "send_to_answer_ms": percentiles(whole_way),
        # No backlog: the second half's whole way is no longer than the first half's.
        "send_to_answer_ms_halves": [
            percentiles(whole_way[:half])["median"],
            percentiles(whole_way[half:])["median"],
        ],
        "node_error": summary.get("error"),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", help="a model file (default: learn an HDL-64E model)")
    parser.add_argument("--points", type=int, default=120_000)
    parser.add_argument("--hz", type=float, default=10.0)
    parser.add_argument("--seconds", type=float, default=30.0)
    parser.add_argument("--publisher", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    from afford.live.names import loopback_config

    os.environ["CYCLONEDDS_URI"] = loopback_config()
    if args.publisher:
        publish(args)
        return
    print(
        f"# {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"load average {os.getloadavg()[0]:.1f}; python {platform.python_version()}"
    )
    with tempfile.TemporaryDirectory() as folder:
        model = Path(args.model) if args.model else learned_model(Path(folder))
        result = run(args, model)
    result["load_average_after"] = round(os.getloadavg()[0], 1)
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
