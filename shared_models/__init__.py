"""Pydantic v2 schemas of every REST body; imported by the backend and the frontend alike.

Angles in degrees and everything else SI at this boundary, with the unit in the field name.
"""

from shared_models.common import ErrorBody, ErrorItem, Health
from shared_models.sensitivity import (
    SensitivityJob,
    SensitivityOptions,
    SensitivityRequest,
    SensitivityResponse,
)
from shared_models.vessels import ParameterInfo, SteeringInfo, VesselDetail, VesselSummary

__all__ = [
    "ErrorBody",
    "ErrorItem",
    "Health",
    "ParameterInfo",
    "SensitivityJob",
    "SensitivityOptions",
    "SensitivityRequest",
    "SensitivityResponse",
    "SteeringInfo",
    "VesselDetail",
    "VesselSummary",
]
