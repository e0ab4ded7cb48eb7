"""The 280-behaviour reference set written by afford 0.2.0 replays bit-identically.

40 scenes (8 per sampler, stored as JSON) x 7 behaviours: outcomes, reasons, effects (float64,
exact), trajectories (sha256 of their bytes) and the noisy range image (sha256). A change to the
world builder, the scanner or the behaviour loop that moves any of them fails here.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from afford.sim.samplers import sample_scene

REFERENCE = json.loads((Path(__file__).parent / "reference" / "behaviours_v020.json").read_text())
CASES = REFERENCE["cases"]


def test_reference_has_280_behaviours():
    assert len(CASES) == 40
    assert sum(len(case["success"]) for case in CASES) == 280
    assert {case["sampler"] for case in CASES} == {"clutter", "hanging", "ramp", "gap", "furniture"}


@pytest.mark.parametrize("case", CASES, ids=[f"{c['sampler']}-{c['seed']}" for c in CASES])
def test_behaviours_replay_bit_identically(case):
    import sys

    sys.path.insert(0, str(Path(__file__).parent / "reference"))
    from make_reference import record

    replay = record(case["scene"], case["seed"])
    assert replay["success"] == case["success"]
    assert replay["reasons"] == case["reasons"]
    assert replay["effects"] == case["effects"]
    assert replay["trajectory_shape"] == case["trajectory_shape"]
    assert replay["trajectory_sha256"] == case["trajectory_sha256"]
    assert replay["range_image_sha256"] == case["range_image_sha256"]


@pytest.mark.parametrize("case", CASES[::8], ids=lambda c: c["sampler"])
def test_samplers_draw_the_reference_scenes(case):
    assert sample_scene(case["sampler"], seed=case["seed"]).to_dict() == case["scene"]
