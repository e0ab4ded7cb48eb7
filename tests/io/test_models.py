"""Model files: bit-identical round trip; corrupt, truncated, tampered and foreign files refused;
afford 0.2.0's files (schema version 1) still read."""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

from afford.errors import InputError
from afford.io import models as models_module
from afford.io.models import load_model, read_model, save_model
from afford.learning import AffordanceModel, LearningConfig

V020 = Path(__file__).parents[1] / "fixtures" / "v020"
PROVENANCE = {
    "behaviour_names": [f"turn{a:+d}" for a in range(-60, 61, 20)],
    "rotation_deg": [float(a) for a in range(-60, 61, 20)],
    "robot": {"total_mass_kg": 22.0},
    "training": {"dataset_id": "synthetic-21", "n_samples": 300},
    "cv": [{"accuracy": 0.9}] + [None] * 6,
    "search": [None] * 7,
}


@pytest.fixture(scope="module")
def data():
    rng = np.random.default_rng(21)
    X = rng.random((300, 50)).astype(np.float32)
    Y = (X[:, :7] + 0.3 * rng.standard_normal((300, 7)) > 0.5).astype(np.int8)
    return X, Y


@pytest.fixture(scope="module")
def saved(data, tmp_path_factory):
    X, Y = data
    Y = Y.copy()
    Y[:, 6] = 1  # one constant behaviour travels too
    model = AffordanceModel(
        LearningConfig(n_relevant=8, C=10.0, n_iterations=100),
        feature_config={"grid_size": 5, "overlap": True},
        scanner={"max_range_m": 8.0},
    ).fit(X, Y)
    path = tmp_path_factory.mktemp("model") / "model.npz"
    save_model(model, path, provenance=PROVENANCE)
    return model, path


def members(path) -> dict[str, bytes]:
    with zipfile.ZipFile(path) as archive:
        return {name: archive.read(name) for name in archive.namelist()}


def write_members(path, contents: dict[str, bytes]) -> None:
    with zipfile.ZipFile(path, "w") as archive:
        for name, blob in contents.items():
            archive.writestr(name, blob)


def npy(array: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, array, allow_pickle=False)
    return buffer.getvalue()


def metadata_of(path) -> dict:
    with np.load(path, allow_pickle=False) as archive:
        return json.loads(archive["metadata"].tobytes().decode())


def test_round_trip_is_bit_identical(data, saved, tmp_path):
    X, _ = data
    model, path = saved
    loaded = read_model(path)
    assert np.array_equal(model.decision_function(X), loaded.model.decision_function(X))
    assert np.array_equal(model.predict(X), loaded.model.predict(X))
    for a, b in zip(model.behaviours_, loaded.model.behaviours_, strict=True):
        assert np.array_equal(a.selected, b.selected) and np.array_equal(a.coef, b.coef)
        assert a.intercept == b.intercept and np.array_equal(a.relevance, b.relevance)
    assert loaded.model.behaviour_configs_ == model.behaviour_configs_
    assert loaded.model.config == model.config
    np.testing.assert_array_equal(loaded.model.class_counts_, model.class_counts_)
    np.testing.assert_array_equal(loaded.model.classes_, [0, 1])
    assert loaded.provenance["robot"] == {"total_mass_kg": 22.0}
    assert loaded.provenance["cv"][0] == {"accuracy": 0.9}
    assert loaded.provenance["behaviour_names"] == PROVENANCE["behaviour_names"]
    assert loaded.model.feature_config == {"grid_size": 5, "overlap": True}
    # Saving the loaded model again gives the same arrays and the same checksum-covered content.
    again = tmp_path / "again.npz"
    save_model(loaded.model, again, provenance=loaded.provenance)
    first, second = metadata_of(path), metadata_of(again)
    for meta in (first, second):
        meta.pop("created_utc")
        meta.pop("checksum")
    assert first == second
    assert np.array_equal(load_model(again).decision_function(X), model.decision_function(X))


def test_any_number_of_behaviours_and_labels_round_trip(data, tmp_path):
    X, Y = data
    config = LearningConfig(n_relevant=5, C=1.0, n_iterations=50)
    for target in (Y[:, 2], Y[:, :3], np.where(Y[:, 0] == 1, "ok", "blocked")):
        model = AffordanceModel(config).fit(X, target)
        path = tmp_path / f"model{np.ndim(target)}{target.dtype.kind}.npz"
        save_model(model, path)
        loaded = load_model(path)
        np.testing.assert_array_equal(loaded.predict(X), model.predict(X))
        np.testing.assert_array_equal(loaded.decision_function(X), model.decision_function(X))


def test_metadata_records_what_the_issue_asks(saved):
    _, path = saved
    meta = metadata_of(path)
    assert meta["format"] == "afford-model" and meta["schema_version"] == 2
    assert {"afford", "numpy", "scikit-learn"} <= set(meta["versions"])
    assert meta["training"]["dataset_id"] == "synthetic-21"
    assert meta["training"]["n_samples"] == 300
    assert meta["training"]["class_counts"][6] == [0, 300]
    assert [b["config"]["C"] for b in meta["behaviours"]] == [10.0] * 7
    assert [b["constant"] for b in meta["behaviours"]] == [False] * 6 + [True]
    assert meta["behaviours"][0]["classes"] == [0, 1]
    assert meta["checksum"]["algorithm"] == "sha256" and len(meta["checksum"]["hex"]) == 64
    assert meta["feature_config"] == {"grid_size": 5, "overlap": True}


def test_a_020_file_reads_with_its_settings_and_provenance():
    saved = read_model(V020 / "model20.npz")
    assert saved.metadata["schema_version"] == 1
    assert [c.n_relevant for c in saved.model.behaviour_configs_] == [20] * 7
    assert saved.model.behaviour_configs_[0].solver == "liblinear"
    assert saved.provenance["behaviour_names"][0] == "turn-60"
    assert saved.provenance["rotation_deg"][6] == 60.0
    assert saved.model.scanner is not None and saved.model.feature_config is not None


def test_refuses_to_overwrite_without_asking(saved):
    model, path = saved
    with pytest.raises(InputError, match="exists"):
        save_model(model, path)


def test_missing_and_foreign_files(tmp_path):
    with pytest.raises(InputError, match="no such model file"):
        load_model(tmp_path / "absent.npz")
    junk = tmp_path / "junk.npz"
    junk.write_bytes(b"definitely not a zip archive")
    with pytest.raises(InputError, match="unreadable"):
        load_model(junk)
    other = tmp_path / "other.npz"
    np.savez(other, weights=np.zeros(3))
    with pytest.raises(InputError, match="not an afford model"):
        load_model(other)


@pytest.mark.parametrize("keep", [0.3, 0.6, 0.95])
def test_truncated_file_refused(saved, tmp_path, keep):
    _, path = saved
    blob = path.read_bytes()
    cut = tmp_path / "cut.npz"
    cut.write_bytes(blob[: int(len(blob) * keep)])
    with pytest.raises(InputError, match="model"):
        load_model(cut)


def test_flipped_byte_refused(saved, tmp_path):
    _, path = saved
    blob = bytearray(path.read_bytes())
    # Flip a byte inside the coef member's data (zip stored uncompressed, so it is findable).
    with zipfile.ZipFile(path) as archive:
        info = archive.getinfo("coef.npy")
    blob[info.header_offset + 30 + len(info.filename) + 130] ^= 0x40
    bad = tmp_path / "flipped.npz"
    bad.write_bytes(bytes(blob))
    with pytest.raises(InputError, match="model"):
        load_model(bad)


def test_tampered_array_refused_by_checksum(saved, tmp_path):
    _, path = saved
    contents = members(path)
    with np.load(path, allow_pickle=False) as archive:
        coef = archive["coef"].copy()
    coef[0] += 1.0
    contents["coef.npy"] = npy(coef)
    bad = tmp_path / "tampered.npz"
    write_members(bad, contents)
    with pytest.raises(InputError, match="checksum mismatch"):
        load_model(bad)


def with_metadata(path, out, meta: dict):
    """A copy of the model file at ``path`` with its metadata member replaced by ``meta``."""
    contents = members(path)
    contents["metadata.npy"] = npy(np.frombuffer(json.dumps(meta).encode(), np.uint8))
    write_members(out, contents)
    return out


def test_tampered_metadata_refused_by_checksum(saved, tmp_path):
    _, path = saved
    meta = metadata_of(path)
    meta["training"]["n_samples"] = 1_000_000
    bad = with_metadata(path, tmp_path / "meta.npz", meta)
    with pytest.raises(InputError, match="checksum mismatch"):
        load_model(bad)


def test_other_schema_version_refused_in_one_line(saved, tmp_path):
    _, path = saved
    meta = metadata_of(path)
    meta["schema_version"] = 4
    bad = with_metadata(path, tmp_path / "v4.npz", meta)
    with pytest.raises(InputError, match="schema version 4; this afford reads versions 1, 2 and 3"):
        load_model(bad)


def test_pickled_member_never_loaded(saved, tmp_path):
    _, path = saved
    contents = members(path)
    buffer = io.BytesIO()
    np.save(buffer, np.array([{"evil": 1}], dtype=object), allow_pickle=True)
    contents["coef.npy"] = buffer.getvalue()
    bad = tmp_path / "pickle.npz"
    write_members(bad, contents)
    with pytest.raises(InputError, match="model"):
        load_model(bad)


def test_extra_or_missing_member_refused(saved, tmp_path):
    _, path = saved
    contents = members(path)
    extra = dict(contents, **{"payload.npy": npy(np.zeros(2))})
    write_members(tmp_path / "extra.npz", extra)
    with pytest.raises(InputError, match="unexpected members"):
        load_model(tmp_path / "extra.npz")
    missing = {k: v for k, v in contents.items() if k != "relevance.npy"}
    write_members(tmp_path / "missing.npz", missing)
    with pytest.raises(InputError, match="unexpected members"):
        load_model(tmp_path / "missing.npz")


def test_consistent_checksum_but_bad_content_refused(saved, tmp_path, monkeypatch):
    """Someone who recomputes the checksum still cannot smuggle in out-of-range indices."""
    model, path = saved
    arrays = models_module.model_arrays(model)
    arrays["selected"] = arrays["selected"].copy()
    arrays["selected"][0] = 10_000
    monkeypatch.setattr(models_module, "model_arrays", lambda m: arrays)
    bad = tmp_path / "indices.npz"
    save_model(model, bad)
    with pytest.raises(InputError, match="out of range"):
        load_model(bad)


def npy_header_only(shape, descr="<f8") -> bytes:
    """The bytes of a ``.npy`` member whose header claims ``shape`` and holds 64 bytes."""
    buffer = io.BytesIO()
    np.lib.format.write_array_header_1_0(
        buffer, {"descr": descr, "fortran_order": False, "shape": shape}
    )
    return buffer.getvalue() + b"\0" * 64


@pytest.mark.parametrize("member", ["coef", "relevance", "metadata"])
def test_a_member_claiming_a_huge_shape_is_refused_before_allocating(
    saved, tmp_path, monkeypatch, member
):
    _, path = saved
    contents = members(path)
    descr = "|u1" if member == "metadata" else "<f8"
    contents[f"{member}.npy"] = npy_header_only((10**6, 10**6), descr)
    bad = tmp_path / "huge.npz"
    write_members(bad, contents)
    monkeypatch.setattr(models_module.np, "load", lambda *a, **k: pytest.fail("np.load called"))
    with pytest.raises(InputError, match=rf"member '{member}' claims shape \(1000000, 1000000\)"):
        load_model(bad)


def test_a_member_larger_than_the_metadata_allows_is_refused_before_it_is_read(saved, tmp_path):
    _, path = saved
    contents = members(path)
    contents["coef.npy"] = npy(np.zeros(7 * 50 + 1))  # k = 7 behaviours on F = 50 features
    bad = tmp_path / "big.npz"
    write_members(bad, contents)
    with pytest.raises(InputError, match="more than 350 elements for 7 behaviours on 50 features"):
        load_model(bad)


@pytest.mark.parametrize("constant", ["NaN", "Infinity", "-Infinity"])
def test_nan_in_the_metadata_is_refused_in_one_line_exit_2(saved, tmp_path, capsys, constant):
    from afford.cli import main

    _, path = saved
    text = json.dumps(metadata_of(path)).replace('"n_samples": 300', f'"n_samples": {constant}')
    assert constant in text
    contents = members(path)
    contents["metadata.npy"] = npy(np.frombuffer(text.encode(), np.uint8))
    bad = tmp_path / "nan.npz"
    write_members(bad, contents)
    with pytest.raises(InputError, match=f"holds {constant}"):
        load_model(bad)
    image = tmp_path / "image.npy"
    np.save(image, np.full((360, 360), 2.0, np.float32))
    assert main(["predict", str(bad), str(image)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and constant in err


def test_deeply_nested_metadata_is_refused_in_one_line(saved, tmp_path):
    _, path = saved
    meta = metadata_of(path)
    for depth, reason in ((900, "checksum mismatch"), (100_000, "nested too deeply")):
        text = json.dumps(meta)[:-1] + ', "deep": ' + "[" * depth + "]" * depth + "}"
        contents = members(path)
        contents["metadata.npy"] = npy(np.frombuffer(text.encode(), np.uint8))
        bad = tmp_path / f"deep{depth}.npz"
        write_members(bad, contents)
        with pytest.raises(InputError, match=reason) as error:
            load_model(bad)
        assert "\n" not in str(error.value)


# -- the hgb kind (issue 24, item 3) ----------------------------------------------------------


@pytest.fixture(scope="module")
def saved_hgb(data, tmp_path_factory):
    from afford.learning import BoostedAffordanceModel, BoostingConfig

    X, Y = data
    Y = Y.copy()
    Y[:, 6] = 1  # a constant behaviour: no trees
    model = BoostedAffordanceModel(BoostingConfig(max_iter=8), n_threads=1).fit(X, Y)
    path = tmp_path_factory.mktemp("hgb") / "hgb.npz"
    save_model(model, path, provenance=PROVENANCE)
    return model, path


def test_an_hgb_file_round_trips_bit_for_bit_without_pickle(data, saved_hgb):
    X, _ = data
    model, path = saved_hgb
    loaded = read_model(path)
    assert loaded.metadata["kind"] == "hgb" and loaded.metadata["schema_version"] == 3
    assert np.array_equal(loaded.model.decision_function(X), model.decision_function(X))
    assert loaded.provenance["behaviour_names"] == PROVENANCE["behaviour_names"]
    assert set(members(path)) == {f"{name}.npy" for name in models_module.model_trees.MEMBERS}
    with np.load(path, allow_pickle=False) as archive:
        assert not any(archive[name].dtype.hasobject for name in archive.files)


@pytest.mark.parametrize("kind", ["xgb", 7, None])
def test_an_unknown_kind_is_refused_in_one_line_naming_it(saved_hgb, tmp_path, capsys, kind):
    from afford.cli import main

    _, path = saved_hgb
    meta = metadata_of(path)
    meta["kind"] = kind
    bad = with_metadata(path, tmp_path / "kind.npz", meta)
    with pytest.raises(InputError, match=f"model kind {kind!r} in a version 3 file") as error:
        load_model(bad)
    assert "\n" not in str(error.value)
    image = tmp_path / "image.npy"
    np.save(image, np.full((360, 360), 2.0, np.float32))
    assert main(["predict", str(bad), str(image)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "kind" in err and repr(kind) in err


def test_a_kind_that_disagrees_with_the_version_is_refused(saved, saved_hgb, tmp_path):
    meta = metadata_of(saved[1])
    meta["kind"] = "hgb"  # the svm file, relabelled
    with pytest.raises(InputError, match="model kind 'hgb' in a version 2 file"):
        load_model(with_metadata(saved[1], tmp_path / "relabelled.npz", meta))
    meta = metadata_of(saved_hgb[1])
    meta["schema_version"] = 2
    with pytest.raises(InputError, match="model kind 'hgb' in a version 2 file"):
        load_model(with_metadata(saved_hgb[1], tmp_path / "v2.npz", meta))


@pytest.mark.parametrize(
    ("member", "change", "reason"),
    [
        ("node_left", lambda a: np.where(a > 0, 0, a), "children are not after it"),
        ("node_feature", lambda a: a + 10_000, "node features out of range"),
        ("node_leaf", lambda a: a * 2, "other than 0 and 1"),
        ("node_value", lambda a: np.where(np.arange(a.size) == 0, np.nan, a), "NaN or infinity"),
        ("tree_nodes", lambda a: a[::-1].copy(), "inconsistent"),
    ],
)
def test_consistent_checksum_but_bad_trees_refused(
    saved_hgb, tmp_path, monkeypatch, member, change, reason
):
    """A recomputed checksum still cannot smuggle in a walk that never ends or reads afar."""
    model, _ = saved_hgb
    arrays = models_module.model_arrays(model)
    arrays[member] = change(arrays[member]).astype(arrays[member].dtype)
    monkeypatch.setattr(models_module, "model_arrays", lambda m: arrays)
    bad = tmp_path / "trees.npz"
    save_model(model, bad)
    with pytest.raises(InputError, match=reason):
        load_model(bad)


def test_an_hgb_file_with_svm_members_is_refused(saved, saved_hgb, tmp_path):
    contents = members(saved[1])
    contents["metadata.npy"] = members(saved_hgb[1])["metadata.npy"]
    write_members(tmp_path / "mixed.npz", contents)
    with pytest.raises(InputError, match="unexpected members"):
        load_model(tmp_path / "mixed.npz")
