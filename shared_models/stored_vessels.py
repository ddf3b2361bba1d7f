"""POST /vessels: a ship a user defines, from a coefficient table or from main particulars
(api-contract.md, "Version 1.2 additions", "Stored vessels")."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field

from shared_models.common import MAX_NAME_LENGTH, MAX_OVERRIDES, Finite, ParameterName, Schema
from shared_models.vessels import VesselDetail

MAX_VESSEL_NAME = 100
MAX_TEXT = 2000
STORED_VESSEL_ID_PATTERN = r"^s-[0-9a-f]{16}$"


class TableVessel(Schema):
    """A family and its complete coefficient table, or a ``base`` vessel and the values replacing its own."""

    from_: Literal["table"] = Field(alias="from", description="'table': the coefficients are given.")
    name: str = Field(min_length=1, max_length=MAX_VESSEL_NAME, description="The ship's name.")
    family: str | None = Field(
        None,
        max_length=MAX_NAME_LENGTH,
        description="The equations (rpmm4, son_nomoto, mariner, nomoto, mmg: GET /vessels names each "
        "built-in ship's): then `parameters` gives every parameter the family reads (a missing one is "
        "refused, naming it and listing the family's names). Exactly one of `family` and `base`.",
    )
    base: str | None = Field(
        None,
        max_length=MAX_NAME_LENGTH,
        description="An existing vessel (built-in or stored id) whose table `parameters` changes: absolute "
        "values, each within the base's admissible range. Exactly one of `family` and `base`.",
    )
    options: dict[str, Any] | None = Field(
        None,
        max_length=16,
        description="The family's options (with `family` only; default: those of the family's first "
        "built-in ship), e.g. {'rudder': 'two'} for rpmm4.",
    )
    parameters: dict[ParameterName, Finite] = Field(
        default_factory=dict,
        max_length=4 * MAX_OVERRIDES,
        description="Parameter name -> value in the unit GET /vessels/{id} gives (absolute, never a scale).",
    )
    description: str = Field("", max_length=MAX_TEXT, description="What the ship is; shown with it.")
    source: str = Field(
        "", max_length=MAX_TEXT, description="Where the coefficients come from (a tank, a paper)."
    )
    hull_style: Literal["naval", "container", "cargo", "tanker"] | None = Field(
        None, description="How viewers draw it (default: the base's, or the family's first built-in ship's)."
    )


class ParticularsVessel(Schema):
    """A ship from its main particulars, every coefficient from published regressions (docs/own-ship.md)."""

    from_: Literal["particulars"] = Field(alias="from", description="'particulars': main particulars given.")
    name: str = Field(min_length=1, max_length=MAX_VESSEL_NAME, description="The ship's name.")
    model: Literal["mmg", "linear"] = Field(
        "mmg",
        description="'mmg': the MMG standard method with roll (4 DOF, family mmg4); 'linear': Clarke et al. "
        "(1983).",
    )
    particulars: dict[ParameterName, Finite | int] = Field(
        max_length=64,
        description="The main particulars, each named with its unit (length_m, beam_m, draught_m, "
        "block_coefficient, ...; docs/own-ship.md lists them, their units and ranges).",
    )


class DefinitionVessel(Schema):
    """A definition's JSON form as GET /vessels/{id} answers it (``definition``): a ship stored elsewhere,
    or one a study kept after it was deleted, stored again (the same definition: the same id)."""

    from_: Literal["definition"] = Field(alias="from", description="'definition': the whole definition.")
    definition: dict[str, Any] = Field(
        description="The JSON form of a vessel definition (docs/model.md, 'Defining a vessel'); its 'id' is "
        "ignored (the content gives it)."
    )


VesselRequest = Annotated[TableVessel | ParticularsVessel | DefinitionVessel, Field(discriminator="from_")]


class StoredVessel(VesselDetail):
    """A stored ship as POST /vessels answers it (GET /vessels/{id} answers the same without the token)."""

    model: str = Field(
        description="The model its equations are: the family's name ('mmg' for the MMG standard method, "
        "'linear' for Clarke's sway-yaw model, ...)."
    )
    warnings: list[str] = Field(
        default_factory=list,
        description="Where a particular lies outside the data a regression was fitted on (the regression "
        "and its range), and the defaults taken.",
    )
    definition: dict[str, Any] = Field(
        description="The stored definition (its JSON form: family, options, parameter table with every "
        "source): POST it back as it is to another RudderLab (docs/model.md, 'Defining a vessel')."
    )
    delete_token: str | None = Field(
        None,
        description="The creator's token for DELETE /vessels/{id}, given once in the 201 answer (null on "
        "a repeat: only the first creator has it).",
    )
