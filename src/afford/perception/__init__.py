"""Perception: the paper's range-image features (section 4.1), named, fast and economical.

>>> from afford.perception import extract_features, feature_name
>>> f = extract_features(image)              # doctest: +SKIP  (3900 float32 values)
>>> feature_name(0)
'L0 r0c0 distance min'
"""

from afford.perception.features import (
    FeatureExtractor,
    check_range_image,
    extract_features,
    normal_angles,
)
from afford.perception.layout import (
    FEATURE_DTYPE,
    GROUPS,
    FeatureConfig,
    FeatureInfo,
    bin_edges_deg,
    feature_index,
    feature_info,
    feature_name,
    feature_table,
    grid_layout,
    n_features,
)

__all__ = [
    "FEATURE_DTYPE",
    "GROUPS",
    "FeatureConfig",
    "FeatureExtractor",
    "FeatureInfo",
    "bin_edges_deg",
    "check_range_image",
    "extract_features",
    "feature_index",
    "feature_info",
    "feature_name",
    "feature_table",
    "grid_layout",
    "n_features",
    "normal_angles",
]
