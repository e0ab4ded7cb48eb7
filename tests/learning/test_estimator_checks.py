"""scikit-learn's own conformance checks on the per-behaviour pipeline, on the models (the
``svm`` kind's and the ``hgb`` kind's, built from flat parameters and from a config) and on
perception's :class:`FeatureExtractor` transformer."""

from __future__ import annotations

import warnings

import pytest
from sklearn.exceptions import SkipTestWarning
from sklearn.utils import estimator_checks
from sklearn.utils.estimator_checks import parametrize_with_checks

from afford.learning import (
    AffordanceModel,
    BehaviourClassifier,
    BoostedAffordanceModel,
    BoostingConfig,
    LearningConfig,
    behaviour_pipeline,
)
from afford.learning.boosting import BoostedBehaviourClassifier
from afford.perception import FeatureConfig, FeatureExtractor
from afford.sensors import read_sensor

#: A Pipeline fits the estimators in its ``steps`` in place (scikit-learn's own design, the same
#: for any Pipeline): its ``steps`` parameter changes in ``fit``.
PIPELINE_FITS_STEPS_IN_PLACE = "a Pipeline fits the estimators of its `steps` in place"
EXPECTED_FAILURES = {
    "Pipeline": {
        "check_estimators_overwrite_params": PIPELINE_FITS_STEPS_IN_PLACE,
        "check_dont_overwrite_parameters": PIPELINE_FITS_STEPS_IN_PLACE,
    }
}

#: Ten trees and one thread keep the boosted models' checks quick on a shared machine.
FEW_TREES = BoostingConfig(max_iter=10)


@parametrize_with_checks(
    [
        BehaviourClassifier(),
        behaviour_pipeline(),
        AffordanceModel(),
        # The settings as one LearningConfig (afford 0.3's way): it fills the flat parameters.
        AffordanceModel(LearningConfig(n_relevant=3, C=10.0)),
        BoostedBehaviourClassifier(FEW_TREES, n_threads=1),
        BoostedAffordanceModel(max_iter=10, n_threads=1),
        # On ReliefF's most relevant features (fewer than the checks' data has, or more).
        BoostedAffordanceModel(max_iter=10, n_relevant=2, n_threads=1),
        # FeatureExtractor takes a stack of range images (n, rows, cols), not a 2-D table: its
        # tags say so (two_d_array False, three_d_array True), and scikit-learn then runs only
        # check_estimator_cloneable on it (the rest it skips, with a SkipTestWarning).
        # test_feature_extractor_passes_the_checks_that_take_no_data runs those that apply;
        # tests/learning/test_sklearn_pipeline.py their 3-D equivalents.
        FeatureExtractor(),
    ],
    expected_failed_checks=lambda estimator: EXPECTED_FAILURES.get(type(estimator).__name__, {}),
)
def test_sklearn_compatible_estimator(estimator, check):
    check(estimator)


#: scikit-learn's checks that feed no data: the parameters, clone, repr, tags, init, mixins.
#: Every other check of ``parametrize_with_checks`` fits or transforms 2-D arrays.
DATA_FREE_CHECKS = (
    "check_estimator_cloneable",
    "check_estimator_tags_renamed",
    "check_valid_tag_types",
    "check_estimator_repr",
    "check_no_attributes_set_in_init",
    "check_do_not_raise_errors_in_init_or_set_params",
    "check_mixin_order",
    "check_parameters_default_constructible",
    "check_get_params_invariance",
    "check_set_params",
)


@pytest.mark.parametrize("check_name", DATA_FREE_CHECKS)
@pytest.mark.parametrize(
    "extractor",
    [
        FeatureExtractor(),
        FeatureExtractor(FeatureConfig(image_shape=(16, 450)), read_sensor("vlp16"), [0, 7]),
    ],
    ids=["paper", "vlp16-select"],
)
def test_feature_extractor_passes_the_checks_that_take_no_data(extractor, check_name):
    getattr(estimator_checks, check_name)("FeatureExtractor", extractor)


def test_the_feature_extractor_tags_say_it_takes_images():
    tags = FeatureExtractor().__sklearn_tags__()
    assert not tags.input_tags.two_d_array and tags.input_tags.three_d_array
    assert tags.transformer_tags.preserves_dtype == ["float32"]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        checks = [
            check.func.__name__
            for _, check in estimator_checks.estimator_checks_generator(FeatureExtractor())
        ]
    assert checks == ["check_estimator_cloneable"]
    assert any(issubclass(w.category, SkipTestWarning) for w in caught)
