"""scikit-learn's own conformance checks on the per-behaviour pipeline and on the model."""

from __future__ import annotations

from sklearn.utils.estimator_checks import parametrize_with_checks

from afford.learning import AffordanceModel, BehaviourClassifier, behaviour_pipeline

#: A Pipeline fits the estimators in its ``steps`` in place (scikit-learn's own design, the same
#: for any Pipeline): its ``steps`` parameter changes in ``fit``.
PIPELINE_FITS_STEPS_IN_PLACE = "a Pipeline fits the estimators of its `steps` in place"
EXPECTED_FAILURES = {
    "Pipeline": {
        "check_estimators_overwrite_params": PIPELINE_FITS_STEPS_IN_PLACE,
        "check_dont_overwrite_parameters": PIPELINE_FITS_STEPS_IN_PLACE,
    }
}


@parametrize_with_checks(
    [BehaviourClassifier(), behaviour_pipeline(), AffordanceModel()],
    expected_failed_checks=lambda estimator: EXPECTED_FAILURES.get(type(estimator).__name__, {}),
)
def test_sklearn_compatible_estimator(estimator, check):
    check(estimator)
