"""A ship from its main particulars, as a vessel definition (issue 26, the physics half).

:class:`Particulars` (``inputs.py``) are the inputs, checked for physical sense; :func:`mmg_definition`
(``mmg.py``) makes a definition of the family ``mmg4`` (the MMG standard method, as the KVLCC2 ships, with
a roll DOF)
from published regressions (``regressions.py``, the B-series propeller in ``bseries.py``);
:func:`linear_definition` (``linear.py``) a definition of the family ``sway_yaw``, Clarke et al.
(1983)'s linear model. Both return the warnings of particulars that lie outside a regression's data.
Pure numpy/scipy; ``docs/own-ship.md``.
"""

from __future__ import annotations

from typing import Any

from backend.ships.errors import DefinitionError
from backend.ships.particulars.inputs import Particulars
from backend.ships.particulars.linear import linear_definition
from backend.ships.particulars.mmg import mmg_definition
from backend.ships.vessels.definition import VesselDefinition

__all__ = ["MODELS", "Particulars", "from_particulars", "linear_definition", "mmg_definition"]

MODELS = {"mmg": mmg_definition, "linear": linear_definition}


def from_particulars(
    model: Any, particulars: Any, name: str, vessel_id: str = "own_ship"
) -> tuple[VesselDefinition, list[str]]:
    """The definition of ``model`` (``"mmg"`` or ``"linear"``, the API's names) from the particulars' JSON
    object (:meth:`Particulars.from_json`), and the warnings; :class:`DefinitionError` naming ``model`` or
    ``particulars.<name>``."""
    make = MODELS.get(model) if isinstance(model, str) else None
    if make is None:
        raise DefinitionError(
            f"model must be one of {', '.join(MODELS)}, got {model!r:.40}", "model", tuple(MODELS)
        )
    return make(Particulars.from_json(particulars), name, vessel_id)
