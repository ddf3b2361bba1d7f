"""The service's warm-up: every kernel compiled (or loaded from numba's cache), then every kind of request
answered once in-process, so that the first request after /health says 200 is as fast as the tenth.

:func:`backend.ships.simulate.warm_up` compiles the RK4 kernels and each vessel's right-hand side. What
remains on a first request is Python's own first-call work (pydantic's serializers, scipy's first
eigen-decomposition and state-space conversion, numpy's first calls in the manoeuvre metrics): about
10 ms once per process (``python -m benchmarks.first_request``). :func:`warm_requests` pays it here: each
endpoint's request, parsed from JSON as a client's would be, through the same conversion functions the
routes call, for every vessel (each rudder command kind, the linear model, a linearisation, each standard
manoeuvre, the dynamics endpoint, a small sensitivity study) and rendered to bytes.
"""

from __future__ import annotations

import gc
import json
import time
from typing import Any

from backend.api.convert import dynamics, linearizations, manoeuvres, sensitivity, simulations
from backend.ships import sensitivity as ships_sensitivity
from backend.ships import simulate
from backend.ships.vessels import VESSELS
from shared_models.commands import COMMAND_SCHEMAS
from shared_models.dynamics import DynamicsRequest
from shared_models.linearization import LinearizationRequest
from shared_models.manoeuvres import REQUESTS, manoeuvre_request
from shared_models.sensitivity import SensitivityRequest
from shared_models.simulation import SimulationRequest

RUDDERS: tuple[dict[str, Any], ...] = tuple(
    c.model_json_schema()["examples"][0] for c in COMMAND_SCHEMAS
)  # every command kind: each schema's example
MANOEUVRES = tuple(REQUESTS)  # every manoeuvre kind
ENVIRONMENT: dict[str, Any] = {  # current, wind and waves: the loads and the wave elevation series
    "current": {"speed_m_s": 0.5, "towards_deg": 45},
    "wind": {"speed_m_s": 10, "from_deg": 90},
    "waves": {"significant_height_m": 1, "peak_period_s": 8, "from_deg": 90, "components": 5, "seed": 1},
}


def _parse(model: type[Any], body: dict[str, Any]) -> Any:
    return model.model_validate_json(json.dumps(body))


def warm_requests() -> float:
    """Every kind of request once per vessel (module doc); returns seconds (about 1-2 s)."""
    t0 = time.perf_counter()
    for vessel in VESSELS:
        for rudder in RUDDERS:
            req = _parse(SimulationRequest, {"vessel": vessel, "duration_s": 20, "rudder": rudder})
            for fmt in ("json", "csv", "mat"):
                simulations.run(req, fmt, None)  # type: ignore[arg-type]  # no budget: a short run
        if VESSELS[vessel].loads is not None:  # a vessel without windage data takes no wind or waves
            sea = {"vessel": vessel, "duration_s": 20, "rudder": RUDDERS[0], "environment": ENVIRONMENT}
            simulations.run(_parse(SimulationRequest, sea), "json", None)  # type: ignore[arg-type]
            dyn_sea = {
                "vessel": vessel,
                "state": {},
                "rudder_rad": 0.1,
                "environment": ENVIRONMENT,
                "time_s": 1,
            }
            dynamics.run_dynamics(_parse(DynamicsRequest, dyn_sea)).model_dump_json()
        linear = {"vessel": vessel, "duration_s": 20, "model": "linear", "rudder": RUDDERS[0]}
        simulations.run(_parse(SimulationRequest, linear), "json", None)  # type: ignore[arg-type]
        linearizations.run_linearization(_parse(LinearizationRequest, {"vessel": vessel})).model_dump_json()
        dyn = {"vessel": vessel, "state": {}, "rudder_rad": 0.1}
        dynamics.run_dynamics(_parse(DynamicsRequest, dyn)).model_dump_json()
        for kind in MANOEUVRES:
            manoeuvres.run_manoeuvre(manoeuvre_request({"vessel": vessel, "kind": kind}), None)
        names = list(ships_sensitivity.default_parameters(VESSELS[vessel]))[:1]
        study = sensitivity.sensitivity_study(
            _parse(SensitivityRequest, {"vessel": vessel, "parameters": names, "tests": ["step"]})
        )
        sensitivity.run_sensitivity(study, "roll", None).model_dump_json()
    return time.perf_counter() - t0


def warm_up() -> float:
    """The kernels, then the requests, then what they left alive frozen out of the garbage collector's
    reach; seconds.

    After the warm-up the process holds a few hundred thousand long-lived objects (numba's dispatchers
    and types, scipy, pydantic's schemas, the vessels). Python's full collection walks every one of them:
    about 130 ms here, landing on whichever request allocates at that moment (a POST /vessels of 10 ms
    took 140). ``gc.freeze()`` moves them to a permanent generation that collections skip, as servers that
    preload their code do; what requests allocate is collected as before."""
    seconds = simulate.warm_up() + warm_requests()
    gc.collect()
    gc.freeze()
    return seconds
