"""A seeded schemathesis run against the service's own OpenAPI document, every operation, every phase
(examples, coverage, fuzzing) and both modes (schema-valid and schema-violating requests): no 5xx, no
response that violates its schema, every status code documented, every schema-violating request rejected.

One check is excluded, with its reason: ``positive_data_acceptance`` flags schema-valid requests that
get a 4xx. The schema cannot enumerate what only the vessel knows (its parameter names, its minimum
speed, a chirp that starts after the run ends), and those are rejected with a 4xx by design.

The budget: ``RUDDERLAB_FUZZ_EXAMPLES`` fuzzing-phase examples per operation (default 30, CI's), with a
fixed seed, ``RUDDERLAB_FUZZ_SEED`` (default 24), so a run is the same cases every time and a big budget
is one on purpose, e.g. (niced: the machine is shared)::

    RUDDERLAB_FUZZ_EXAMPLES=1000 RUDDERLAB_FUZZ_SEED=7 RUDDERLAB_FUZZ_LOG=/tmp/fuzz.log \\
        nice -n 10 .venv/bin/python -m pytest tests/api/test_openapi_fuzz.py

``RUDDERLAB_FUZZ_LOG``: a file that gets one line per case, ``seed method path status seconds``, for
counting cases per operation and status (``python -m tests.api.fuzz_counts LOG`` sums them);
``RUDDERLAB_FUZZ_PATHS``: a regex of the paths to fuzz (a chunk of a long budget). pytest-timeout's bound
grows with the budget (a manoeuvre report takes seconds a case).
"""

from __future__ import annotations

import os
import time

import pytest
import schemathesis
from hypothesis import HealthCheck, seed, settings
from schemathesis.checks import positive_data_acceptance

EXAMPLES = int(os.environ.get("RUDDERLAB_FUZZ_EXAMPLES", "30"))
SEED = int(os.environ.get("RUDDERLAB_FUZZ_SEED", "24"))
LOG = os.environ.get("RUDDERLAB_FUZZ_LOG")
ONLY = os.environ.get("RUDDERLAB_FUZZ_PATHS")
# pytest-timeout's 600 s (pyproject) bounds CI's budget; a big one on purpose takes longer per operation (a
# manoeuvre report is seconds a case), so its bound grows with it
TIMEOUT_S = 600.0 * max(1.0, EXAMPLES / 30)


@pytest.fixture(scope="session")
def api_schema(api_url: str):  # type: ignore[no-untyped-def]
    return schemathesis.openapi.from_url(f"{api_url}/openapi.json")


schema = schemathesis.pytest.from_fixture("api_schema")
if ONLY:  # a chunk of a long budget: the operations whose path matches this regex
    schema = schema.include(path_regex=ONLY)


# The client waits past the service's own bound on a request (GET /health: limits.request_deadline_s, 60 s),
# so that bound decides, not the client's clock: schemathesis's default 10 s read timeout failed two valid
# requests (a manoeuvre report, an uncertainty study) on a CI machine with both cores busy.
CLIENT_TIMEOUT_S = 180.0


@pytest.mark.timeout(TIMEOUT_S)
@schema.parametrize()
@seed(SEED)
@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=list(HealthCheck), database=None)
def test_openapi_fuzz(case) -> None:  # type: ignore[no-untyped-def]
    # call_and_validate's two halves, so that the log has the case before a failing check raises
    t0 = time.monotonic()
    response = case.call(timeout=CLIENT_TIMEOUT_S)
    if LOG:
        with open(LOG, "a", encoding="utf-8") as log:
            elapsed = time.monotonic() - t0
            log.write(f"{SEED} {case.method} {case.operation.path} {response.status_code} {elapsed:.3f}\n")
    case.validate_response(
        response,
        excluded_checks=[positive_data_acceptance],
        transport_kwargs={"timeout": CLIENT_TIMEOUT_S},
    )
