"""Shared pieces: the base model, errors, health."""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, ConfigDict, Field


class Schema(BaseModel):
    """Base of every body: frozen, unknown fields rejected, no type coercion (a bool is not a number)."""

    model_config = ConfigDict(frozen=True, extra="forbid", strict=True)  # strict: no true -> 1.0


def unit(u: str) -> dict[str, Any]:
    """``json_schema_extra`` carrying a field's unit, so a UI can label inputs from the schema."""
    return {"units": u}


class ErrorItem(Schema):
    field: str = Field(description="Dotted path of the offending field, e.g. 'rudder.angle_deg'.")
    message: str = Field(description="What is wrong and what is allowed.")


class ErrorBody(Schema):
    detail: str = Field(description="Summary of the error.")
    errors: list[ErrorItem] = Field(default_factory=list, description="One entry per offending field.")


class Health(Schema):
    status: str = Field(description="'ok' when the service answers.")
    version: str = Field(description="RudderLab version.")
