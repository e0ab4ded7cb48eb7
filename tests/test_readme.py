"""The README's Python example runs as written, also on an unfinished dataset (outcome -1)."""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import numpy as np
import zarr

ROOT = Path(__file__).resolve().parents[1]
DATASET = ROOT / "tests" / "fixtures" / "v020" / "clutter4.zarr"


def test_readme_python_example_runs_on_an_unfinished_dataset(tmp_path):
    unfinished = tmp_path / "unfinished.zarr"
    shutil.copytree(DATASET, unfinished)
    group = zarr.open_group(str(unfinished), mode="r+")
    # Episode 2 was never run: what an interrupted exploration leaves behind.
    group["done"][2] = False
    group["outcomes"][2] = -1
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert len(blocks) == 1
    code = blocks[0].replace('"runs/clutter.zarr"', repr(str(unfinished)))
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)
    assert namespace["features"].shape == (3900,)
    afforded = namespace["model"].predict_image(namespace["episode"].range_image)
    assert afforded.dtype == bool and afforded.shape == (7,)
    # Fitted on the three finished episodes only: it learned no -1 class, and reproduces them
    # (3 episodes, 320 of 3900 features: separable).
    model, data = namespace["model"], namespace["data"]
    assert all(-1 not in classes for classes in model.classes_per_behaviour_)
    done = np.asarray(data.done)
    assert done.tolist() == [True, True, False, True]
    np.testing.assert_array_equal(model.predict(data.features[done]), data.outcomes[done])
