"""The vessel registry: id -> :class:`~backend.ships.vessels.base.Vessel`. A new ship is a module here."""

from __future__ import annotations

from backend.ships.vessels import container_rpmm, container_son_nomoto, mariner, naval_vessel, nomoto
from backend.ships.vessels.base import Vessel

VESSELS: dict[str, Vessel] = {
    v.id: v
    for v in (
        container_rpmm.VESSEL,
        naval_vessel.VESSEL,
        container_son_nomoto.VESSEL,
        mariner.VESSEL,
        nomoto.CARGO,
        nomoto.TANKER,
    )
}


class UnknownVesselError(KeyError):
    def __init__(self, vessel_id: str) -> None:
        super().__init__(vessel_id)
        self.vessel_id = vessel_id
        self.known = tuple(VESSELS)

    def __str__(self) -> str:
        return f"unknown vessel {self.vessel_id!r}; known vessels: {', '.join(self.known)}"


def get_vessel(vessel_id: str) -> Vessel:
    try:
        return VESSELS[vessel_id]
    except KeyError:
        raise UnknownVesselError(vessel_id) from None
