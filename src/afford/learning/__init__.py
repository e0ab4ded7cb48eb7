"""afford.learning: ReliefF selection and linear SVMs per behaviour (paper 4.3, Algorithms 2, 3).

Public API:

* :class:`ReliefF` - Algorithm 3 as a scikit-learn feature selector (numba, parallel).
* :class:`AffordanceModel` - the seven behaviours' models: ``fit``, ``predict``,
  ``decision_function``, ``predict_image`` (perceptual economy).
* :func:`save_model`, :func:`load_model` - safe model files (npz + JSON, no pickle, checksummed).
* :func:`cross_validate`, :func:`evaluate_model`, :func:`evaluate_predictions`,
  :func:`behaviour_scores` - accuracy beside the majority baseline and balanced accuracy.
* :func:`search_behaviour`, :func:`behaviour_pipeline` - hyper-parameters and the pipeline.
* :func:`learn`, :func:`evaluate`, :func:`predict` - the CLI's library functions (datasets, files).
"""

from afford.learning.evaluation import (
    behaviour_scores,
    cross_validate,
    evaluate_model,
    evaluate_predictions,
)
from afford.learning.model import (
    BEHAVIOUR_ANGLES_DEG,
    C_GRID,
    FEATURE_GRID,
    AffordanceModel,
    behaviour_names,
    behaviour_pipeline,
    search_behaviour,
)
from afford.learning.modelfile import load_model, save_model
from afford.learning.relieff import ReliefF, relieff_weights
from afford.learning.workflow import evaluate, learn, predict

__all__ = [
    "ReliefF",
    "relieff_weights",
    "AffordanceModel",
    "save_model",
    "load_model",
    "behaviour_scores",
    "cross_validate",
    "evaluate_model",
    "evaluate_predictions",
    "search_behaviour",
    "behaviour_pipeline",
    "behaviour_names",
    "BEHAVIOUR_ANGLES_DEG",
    "FEATURE_GRID",
    "C_GRID",
    "learn",
    "evaluate",
    "predict",
]
