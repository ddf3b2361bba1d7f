"""The above-water (windage) and hull-box data of a ship from its main particulars: what the wind and wave
loads (``backend/ships/loads.py``) read, in the form of an entry of ``data/windage.json``.

Neither regression paper gives projected areas; the built-in ships' entries are estimates from their main
dimensions (``windage.json``'s ``estimate`` texts), and a ship from particulars gets the same kind of
estimate by one rule, unless it gives its areas (``frontal_area_m2``, ``lateral_area_m2``):

- length overall L_oa = 1.03 L_pp (a bow and stern overhang of 1.5 % each: KVLCC2 325.5 / 320);
- freeboard f = D - T, with the moulded depth D given (``depth_m``) or D = T / 0.7 (a loaded merchant ship's
  T / D of about 0.7: KVLCC2 20.8 / 30);
- the hull's side above water L_oa f at f / 2, and a deckhouse aft (its centroid 0.4 L_oa aft of midships)
  of 0.3 L_oa f at 2.2 f: A_L = 1.3 L_oa f, s_H = (0.5 + 0.3 x 2.2) / 1.3 f = 0.892 f, s_L = -0.3 x 0.4 /
  1.3 L_oa (the KVLCC2 estimate's proportions: its house is 0.29 of the hull side);
- A_F = B f + 0.7 B x 2.4 f = 2.68 B f (the house 0.7 B wide, 2.4 f high);
- Blendermann's type by the block coefficient, as the 3D hull's style (``mmg.hull_style``): C_b >= 0.78 a
  loaded tanker, >= 0.65 a loaded general cargo ship, below a loaded container ship.

Given areas replace the estimated ones (their centroids stay estimated). The wave loads' box is the ship's
own L, B, T and displacement. The model's origin is midships on the waterline (``origin_below_waterline``
0), as the sway-yaw model's; the MMG model with roll (``mmg4``) puts it at the CG's height, and its
definition sets ``origin_below_waterline`` to d - KG (``particulars/mmg.py``), so that the wind's roll
moment is about the CG; the sway-yaw model has no roll."""

from __future__ import annotations

from typing import Any

from backend.ships.particulars.inputs import Particulars

OVERALL = 1.03  # L_oa / L_pp
DRAUGHT_PER_DEPTH = 0.7  # T / D of a loaded merchant ship, when the depth is not given
HOUSE_AREA, HOUSE_HEIGHT, HOUSE_WIDTH, HOUSE_AFT = 0.3, 2.4, 0.7, 0.4  # of L_oa f, f, B, L_oa


def blendermann_type(block_coefficient: float) -> str:
    """Blendermann (1994)'s ship type for the loads, by fullness (module doc)."""
    if block_coefficient >= 0.78:
        return "tanker_loaded"
    return "cargo_vessel_loaded" if block_coefficient >= 0.65 else "container_ship_loaded"


def windage_of(p: Particulars) -> tuple[dict[str, Any], list[str]]:
    """The windage entry of these particulars (module doc) and the warnings of what was estimated."""
    L, B, T = p.length_m, p.beam_m, p.draught_m
    depth = p.depth_m if p.depth_m is not None else T / DRAUGHT_PER_DEPTH
    f = depth - T
    l_oa = OVERALL * L
    lateral_est = (1.0 + HOUSE_AREA) * l_oa * f
    frontal_est = B * f * (1.0 + HOUSE_WIDTH * HOUSE_HEIGHT)
    s_h = (0.5 + HOUSE_AREA * (1.0 + 0.5 * HOUSE_HEIGHT)) / (1.0 + HOUSE_AREA) * f
    s_l = -HOUSE_AREA * HOUSE_AFT / (1.0 + HOUSE_AREA) * l_oa
    a_l = p.lateral_area_m2 if p.lateral_area_m2 is not None else lateral_est
    a_f = p.frontal_area_m2 if p.frontal_area_m2 is not None else frontal_est
    kind = blendermann_type(p.block_coefficient)
    depth_text = f"depth_m {depth:g} m" + ("" if p.depth_m is not None else f" (T / {DRAUGHT_PER_DEPTH:g})")
    estimate = (
        f"From the main particulars (backend/ships/particulars/windage.py): L_oa = {OVERALL:g} L_pp = "
        f"{l_oa:.4g} m; {depth_text}, freeboard {f:.4g} m; A_L = {a_l:.4g} m^2"
        + (" (given)" if p.lateral_area_m2 is not None else " (1.3 L_oa f: hull side and an aft deckhouse)")
        + f", A_F = {a_f:.4g} m^2"
        + (" (given)" if p.frontal_area_m2 is not None else " (2.68 B f)")
        + f"; s_H {s_h:.4g} m, s_L {s_l:.4g} m; Blendermann type {kind} (C_b {p.block_coefficient:g})."
    )
    entry: dict[str, Any] = {
        "blendermann_type": kind,
        "L_oa": l_oa,
        "A_F": a_f,
        "A_L": a_l,
        "s_L": s_l,
        "s_H": s_h,
        "origin_below_waterline": 0.0,
        "beam": B,
        "draught": T,
        "displacement": p.volume,
        "estimate": estimate,
        "sources": [
            "Blendermann (1994), the wind load coefficients of the type",
            "RudderLab estimate from the main particulars (docs/own-ship.md, 'Wind and waves')",
        ],
    }
    missing = [
        name
        for name, value in (("depth_m", p.depth_m), ("lateral_area_m2", p.lateral_area_m2))
        if value is None
    ] + (["frontal_area_m2"] if p.frontal_area_m2 is None else [])
    warnings = (
        [
            f"windage: {', '.join(missing)} not given; the wind loads use estimated areas A_L {a_l:.4g} m^2, "
            f"A_F {a_f:.4g} m^2 from L, B and a freeboard of {f:.4g} m (docs/own-ship.md, 'Wind and waves')"
        ]
        if missing
        else []
    )
    return entry, warnings
