"""Files written by afford 0.2.0 still open, and give the same values.

``tests/fixtures/v020/`` holds a 4-episode clutter dataset (``afford explore --sampler clutter
--episodes 4 --seed 3 --block-size 2``) and a model learned with 0.2.0 on 12 episodes
(``--features 20 --cv 0``), with that model's predictions and margins on the 4 episodes as
0.2.0 computed them.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from afford.data import open_dataset
from afford.learning import load_model

FIXTURES = Path(__file__).parent / "fixtures" / "v020"
EXPECTED = json.loads((FIXTURES / "model20_on_clutter4.json").read_text())


def test_dataset_of_020_opens_with_its_values():
    data = open_dataset(FIXTURES / "clutter4.zarr")
    assert data.n_episodes == 4
    assert np.asarray(data.done).all()
    np.testing.assert_array_equal(np.asarray(data.outcomes), np.asarray(EXPECTED["outcomes"]))
    features = np.asarray(data.features)
    assert features.shape == (4, 3900) and features.dtype == np.float32
    assert np.isfinite(features).all()


def test_model_of_020_opens_and_predicts_as_it_did():
    model = load_model(FIXTURES / "model20.npz")
    features = np.asarray(open_dataset(FIXTURES / "clutter4.zarr").features)
    np.testing.assert_array_equal(model.predict(features).astype(int), EXPECTED["predict"])
    np.testing.assert_allclose(model.decision_function(features), EXPECTED["decision"], rtol=1e-12)
