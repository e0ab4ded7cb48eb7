"""Perception: the paper's range-image features (section 4.1), named, fast and economical.

>>> from afford.perception import extract_features, feature_name
>>> f = extract_features(image)              # doctest: +SKIP  (3900 float32 values)
>>> feature_name(0)
'L0 r0c0 distance min'
"""

from afford.perception.bins import direction_bins
from afford.perception.features import (
    FeatureExtractor,
    check_range_image,
    extract_features,
    normal_angles,
)
from afford.perception.layout import (
    FEATURE_DTYPE,
    FEATURE_VECTOR_LENGTH,
    GROUPS,
    FeatureConfig,
    FeatureInfo,
    bin_edges_deg,
    feature_blindness,
    feature_index,
    feature_info,
    feature_name,
    feature_table,
    feature_vector_length,
    grid_layout,
)

__all__ = [
    "FEATURE_DTYPE",
    "FEATURE_VECTOR_LENGTH",
    "GROUPS",
    "FeatureConfig",
    "FeatureExtractor",
    "FeatureInfo",
    "bin_edges_deg",
    "check_range_image",
    "direction_bins",
    "extract_features",
    "feature_blindness",
    "feature_index",
    "feature_info",
    "feature_name",
    "feature_table",
    "feature_vector_length",
    "grid_layout",
    "normal_angles",
]
