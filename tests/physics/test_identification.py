"""Identification from trial records (issue 27): the synthetic twin and the refusals.

The twin: records made by the service's own simulation (steering machine, closed-loop zig-zag, RK4) of the
naval vessel with N_|u|r x1.3, Y_|u|v x0.8, N_|u|v x1.2, Y_ur x0.9 in a 20/20 zig-zag and a 35 deg turn
(``benchmarks/identification.py`` makes them); the base of the fit is the published naval vessel. The
estimator never sees the truth's steering machine: it is driven by the recorded rudder.

The 95 % intervals' coverage over 20 seeds is measured by ``python -m benchmarks.identification`` (20
fits are ~1 min on 2 cores, too slow for the suite; docs/identification.md has the numbers). Here a few
seeds check the estimates within 5 % and that the intervals are calibrated: the standardised errors
(estimate - truth) / standard error of the seeds' 16 estimates have a mean square a chi-square / 16
admits (neither intervals too narrow, which miss the truth, nor too wide, which cover it trivially).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.stats

from backend.ships import commands, simulate, work
from backend.ships.build import Variant
from backend.ships.errors import CancelledError
from backend.ships.identification import choice as choosing
from backend.ships.identification import estimate, identify, model, records
from backend.ships.identification.records import IdentificationError
from backend.ships.vessels import get_vessel
from benchmarks import identification as twin

NAVAL = get_vessel(twin.VESSEL)
NAMES = list(twin.TRUTH)
SEEDS = (0, 1, 2, 3)


@pytest.fixture(scope="module")
def noise_free() -> identify.Result:
    return twin.identify_twin(None)


@pytest.fixture(scope="module")
def noisy() -> dict[int, identify.Result]:
    return {seed: twin.identify_twin(seed) for seed in SEEDS}


def test_noise_free_twin_every_estimate_within_1_percent(noise_free: identify.Result) -> None:
    assert noise_free.status == "converged"
    assert noise_free.parameters == tuple(NAMES)
    for e in noise_free.estimates:
        assert e.published == NAVAL.table.published[e.name]
        assert e.value == pytest.approx(e.scale * e.published, rel=1e-12)
        assert abs(e.scale / twin.TRUTH[e.name] - 1.0) < 0.01, (e.name, e.scale)
    # the fitted model reproduces its records to a small part of the measured swing (degrees)
    for fit in noise_free.fit:
        assert fit.errors.rms["heading_deg"] < 0.01
        assert fit.errors.rms["heel_deg"] < 0.01


def test_noisy_twin_within_5_percent_and_intervals_calibrated(noisy: dict[int, identify.Result]) -> None:
    z = []
    for seed, res in noisy.items():
        assert res.status == "converged", seed
        for e in res.estimates:
            truth = twin.TRUTH[e.name]
            assert abs(e.scale / truth - 1.0) < 0.05, (seed, e.name, e.scale)
            se_scale = e.std_error / abs(e.published)
            assert se_scale > 0.0
            z.append((e.scale - truth) / se_scale)
            # the interval is the estimate +- t_95 standard errors, in factors and in values alike
            lo, hi = e.ci95_scale
            assert lo < e.scale < hi
            assert (hi - lo) / 2 == pytest.approx(scipy.stats.t.ppf(0.975, res.dof) * se_scale, rel=1e-9)
            assert sorted(x * e.published for x in e.ci95_scale) == pytest.approx(list(e.ci95), rel=1e-12)
        # noise given exactly: the weighted residuals' variance is 1 (a model that fits down to the noise)
        assert 0.9 < res.s2 < 1.1, (seed, res.s2)
    n = len(z)
    mean_square = float(np.mean(np.square(z)))
    lo, hi = scipy.stats.chi2.ppf([0.0005, 0.9995], n) / n
    assert lo < mean_square < hi, (mean_square, z)


def test_noise_estimated_from_the_records_gives_the_same_fit(noisy: dict[int, identify.Result]) -> None:
    """Without noise levels given, each channel is weighted by its estimated noise, then by its residual
    RMS: the estimates and their errors match those of the fit told the true noise."""
    res = twin.identify_twin(SEEDS[0], give_noise=False)
    given = noisy[SEEDS[0]]
    for e, g in zip(res.estimates, given.estimates, strict=True):
        se = g.std_error / abs(g.published)
        assert abs(e.scale - g.scale) < 0.2 * se, e.name
        assert e.std_error == pytest.approx(g.std_error, rel=0.1)
    for f in res.fit:
        for channel, sigma in twin.NOISE.items():
            assert f.noise[channel] == pytest.approx(sigma, rel=0.05), (f.label, channel)


def test_noise_level_estimate_of_white_noise_on_a_manoeuvre() -> None:
    cols = twin.truth_columns(twin.ZIGZAG_20)
    rng = np.random.default_rng(7)
    cols = twin.noisy(cols, rng)
    rec = records.check_record(cols, "zz", "records.0")
    for channel, sigma in twin.NOISE.items():
        assert records.noise_level(rec, channel) == pytest.approx(sigma, rel=0.1), channel


def test_held_out_zigzag_10_overshoots_of_the_identified_ship(
    noise_free: identify.Result, noisy: dict[int, identify.Result]
) -> None:
    """The identified ship's own 10/10 zig-zag (its steering machine, not the records' rudder) against the
    truth's: within 0.3 deg (the issue's goal), and far closer than the published ship (which is only
    ~0.27 deg off for this mild manoeuvre, so the 0.3 deg alone would not tell a fit from none)."""
    truth = twin.zigzag_overshoots(twin.TRUTH)
    base = twin.zigzag_overshoots({})
    base_error = max(abs(b - t) for b, t in zip(base, truth, strict=True))
    assert base_error > 0.1
    for res in (noise_free, noisy[SEEDS[0]]):
        ident = twin.zigzag_overshoots({e.name: e.scale for e in res.estimates})
        assert len(ident) == len(truth) == 2
        for a, b in zip(ident, truth, strict=True):
            assert abs(a - b) < 0.3
            assert abs(a - b) < 0.1 * base_error


def test_validation_record_predicted_with_its_manoeuvre_metrics() -> None:
    """A held-out record is predicted by the identified model and the base, with the record's zig-zag
    overshoots measured from each trajectory the same way."""
    recs = twin.twin_records(None)
    zz10 = records.check_record(twin.truth_columns(twin.ZIGZAG_10), "zz 10/10", "validation.0")
    res = identify.identify(identify.plan(NAVAL, recs, [zz10], NAMES))
    (v,) = res.validation
    assert v.kind == "zigzag"
    assert v.record_metrics is not None and v.identified_metrics is not None and v.base_metrics is not None
    rec_o, id_o = v.record_metrics.overshoots_deg, v.identified_metrics.overshoots_deg
    base_o = v.base_metrics.overshoots_deg
    assert len(rec_o) >= 2
    for r, i, b in zip(rec_o[:2], id_o[:2], base_o[:2], strict=True):
        assert abs(i - r) < 0.3
        assert abs(i - r) < 0.1 * abs(b - r)
    assert v.identified.rms["heading_deg"] < 0.1 * v.base.rms["heading_deg"]


def test_turning_record_metrics_need_a_position() -> None:
    """A turn held out with its track gets its advance and tactical diameter, measured from the record
    and from the model alike: the identified ship's within 1 % of the record's."""
    recs = twin.twin_records(None)
    r = simulate.simulate(twin.VESSEL, twin.TURN_35, duration=300.0, sample_time=0.1, scales=dict(twin.TRUTH))
    cols = twin.truth_columns(twin.TURN_35)
    cols["north_m"], cols["east_m"] = r.series["north"], r.series["east"]
    turn = records.check_record(cols, "turn", "validation.0")
    res = identify.identify(identify.plan(NAVAL, recs, [turn], NAMES))
    (v,) = res.validation
    assert v.kind == "turning_circle"
    assert v.record_metrics is not None and v.identified_metrics is not None
    assert v.record_metrics.tactical_diameter_m is not None
    assert v.identified_metrics.tactical_diameter_m == pytest.approx(
        v.record_metrics.tactical_diameter_m, rel=0.01
    )
    assert v.identified_metrics.advance_m == pytest.approx(v.record_metrics.advance_m, rel=0.01)


def test_the_model_driven_by_the_recorded_rudder_reproduces_the_run() -> None:
    """The truth's own values driven by its recorded rudder (no steering machine) give back its record:
    the only differences are the linear interpolation of the rudder between 0.1 s samples."""
    cols = twin.truth_columns(twin.ZIGZAG_20)
    rec = records.check_record(cols, "zz", "records.0")
    s = model.setup(NAVAL, rec, None, "records.0")
    outs, status = model.run_variants(NAVAL, s, [Variant(scales=dict(twin.TRUTH)), Variant()])
    assert list(status) == [0, 0]
    truth_ch = model.channels(NAVAL, s, outs[0])
    base_ch = model.channels(NAVAL, s, outs[1])
    swing = float(np.ptp(cols["heading_deg"]))
    truth_err = float(np.max(np.abs(truth_ch["heading_deg"] - cols["heading_deg"])))
    base_err = float(np.max(np.abs(base_ch["heading_deg"] - cols["heading_deg"])))
    assert truth_err < 1e-3 * swing
    assert base_err > 100 * truth_err
    np.testing.assert_allclose(model.series(NAVAL, s, outs[0])["delta"], rec.rudder, atol=1e-12)


def test_parameters_chosen_by_the_sensitivity_measure_when_none_are_given() -> None:
    recs = twin.twin_records(0)
    p = identify.plan(NAVAL, recs, (), None)
    choice = choosing.select(NAVAL, p.records)
    assert len(choice.parameters) == estimate.AUTO_COUNT
    ranked = [n for n, *_ in choice.ranking]
    score = {n: max(x for x in (js, jr, 0.0) if x is not None) for n, js, jr, _ in choice.ranking}
    assert [score[n] for n in ranked] == sorted(score.values(), reverse=True)
    # the chosen keep the ranking's order; every one passed over above the last chosen says why
    assert [n for n in ranked if n in choice.parameters] == list(choice.parameters)
    last = ranked.index(choice.parameters[-1])
    for n, _, _, verdict in choice.ranking[:last]:
        assert verdict.startswith("chosen") == (n in choice.parameters)
        if n not in choice.parameters:
            assert "cannot tell it from" in verdict
    res = identify.identify(p)
    assert res.choice is not None and res.parameters == choice.parameters


def test_several_starts_reach_the_same_minimum(noise_free: identify.Result) -> None:
    """A second start drawn in 0.5 .. 1.5 of every factor ends where the start at the published values did."""
    two = identify.identify(identify.plan(NAVAL, twin.twin_records(None), (), NAMES, starts=2, seed=5))
    for a, b in zip(noise_free.estimates, two.estimates, strict=True):
        assert b.scale == pytest.approx(a.scale, rel=1e-4)
    assert two.runs > noise_free.runs


OFFSETS_DEG = (0.4, -0.5)  # the recorded rudder's offsets from the rudder that drove the truth


def _offset_records() -> list[records.Record]:
    """The noise-free twin records with a rudder sensor offset each (the ship went as the rudder without
    the offset drove it)."""
    out = []
    for (label, command), offset in zip(
        (("zig-zag 20/20", twin.ZIGZAG_20), ("turn 35 deg", twin.TURN_35)), OFFSETS_DEG, strict=True
    ):
        cols = twin.truth_columns(command)
        cols["rudder_deg"] = cols["rudder_deg"] + offset
        out.append(records.check_record(cols, label, label, None))
    return out


def test_rudder_bias_per_record_recovers_the_offsets_and_the_estimates() -> None:
    """Records whose rudder reads 0.4 deg and -0.5 deg off: fitted with ``rudder_bias``, each record's bias
    is its offset (within 0.01 deg, inside its 95 % interval's scale) and every estimate is within 1 % of the
    truth again; fitted without, the offsets bend the estimates by more than that. The held-out record is
    driven by its rudder less the mean bias."""
    recs = _offset_records()
    held = [records.check_record(twin.truth_columns(twin.ZIGZAG_10), "zz10", "zz10", None)]
    res = identify.identify(identify.plan(NAVAL, recs, held, NAMES, rudder_bias=True))
    assert res.status == "converged"
    for fit, offset in zip(res.fit, OFFSETS_DEG, strict=True):
        assert fit.rudder_bias is not None and fit.rudder_bias_std_error is not None
        assert math.degrees(fit.rudder_bias) == pytest.approx(offset, abs=0.01)
        assert fit.errors.rms["heading_deg"] < 0.01
    for e in res.estimates:
        assert abs(e.scale / twin.TRUTH[e.name] - 1.0) < 0.01, (e.name, e.scale)
    assert res.validation[0].rudder_bias == pytest.approx(math.radians(np.mean(OFFSETS_DEG)), abs=1e-4)
    plain = identify.identify(identify.plan(NAVAL, recs, (), NAMES))
    assert all(f.rudder_bias is None for f in plain.fit)
    worst = max(abs(e.scale / twin.TRUTH[e.name] - 1.0) for e in plain.estimates)
    assert worst > 0.01


def test_bounds_given_hold_the_estimates_and_say_so() -> None:
    """Bounds tighter than the admissible range: the estimate of N_|u|r (truth x1.3) stops at the upper
    bound given, 1.2, and says so; the unbounded others stay free. Bounds for a parameter not estimated,
    inverted or beyond the admissible range are refused naming ``bounds.<name>``."""
    res = identify.identify(
        identify.plan(NAVAL, twin.twin_records(None), (), NAMES, factor_bounds={"N_|u|r": (0.5, 1.2)})
    )
    (e,) = [e for e in res.estimates if e.name == "N_|u|r"]
    assert e.at_bound and e.scale == pytest.approx(1.2, abs=1e-6)
    assert any("N_|u|r ended at a bound given for it" in w for w in res.warnings)
    for bad, words in (
        ({"K_p": (0.5, 2.0)}, "not among the parameters"),
        ({"N_|u|r": (2.0, 0.5)}, "lo < hi"),
        ({"N_|u|r": (0.5, math.inf)}, "finite"),
    ):
        with pytest.raises(IdentificationError) as info:
            identify.plan(NAVAL, twin.twin_records(None), (), NAMES, factor_bounds=bad)
        assert info.value.field == f"bounds.{next(iter(bad))}" and words in str(info.value)
    with pytest.raises(IdentificationError) as info:
        identify.plan(NAVAL, twin.twin_records(None), (), ["I_xx"], factor_bounds={"I_xx": (-1.0, 2.0)})
    assert info.value.field == "bounds.I_xx" and "within [1e-09, inf]" in str(info.value)


def test_a_fit_stopped_at_its_evaluation_limit_says_so(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(estimate, "MAX_EVALUATIONS", 2)
    res = identify.identify(identify.plan(NAVAL, twin.twin_records(None), (), NAMES))
    assert res.status == "max_iterations"
    assert any("did not converge" in w for w in res.warnings)
    assert len(res.estimates) == len(NAMES)


def test_a_cancelled_identification_stops() -> None:
    budget = work.Budget()
    budget.cancel()
    p = identify.plan(NAVAL, twin.twin_records(None), (), NAMES)
    with pytest.raises(CancelledError):
        identify.identify(p, budget)


# --- refusals: each names the field -------------------------------------------------------------


def _columns(n: int = 40) -> dict[str, list[float]]:
    t = [0.5 * i for i in range(n)]
    return {
        "time_s": t,
        "rudder_deg": [min(10.0, x) for x in t],
        "heading_deg": [0.1 * x for x in t],
    }


def _refusal(columns: dict[str, list[float]], **kw: object) -> IdentificationError:
    with pytest.raises(IdentificationError) as info:
        records.check_record(columns, "r", "records.0", **kw)  # type: ignore[arg-type]
    return info.value


def test_refused_no_rudder_column() -> None:
    c = _columns()
    del c["rudder_deg"]
    err = _refusal(c)
    assert err.field == "records.0.rudder_deg" and "rudder_deg" in str(err)


def test_refused_no_time_column_and_no_heading_nor_yaw_rate() -> None:
    c = _columns()
    del c["time_s"]
    assert _refusal(c).field == "records.0.time_s"
    c = _columns()
    del c["heading_deg"]
    err = _refusal(c)
    assert err.field == "records.0.heading_deg" and "yaw_rate_deg_s" in str(err)


@pytest.mark.parametrize("bad", [[0.0, 1.0, 1.0], [0.0, 1.0, 0.5]])
def test_refused_time_not_increasing(bad: list[float]) -> None:
    c = _columns()
    c["time_s"][5:8] = [c["time_s"][5] + x for x in bad]
    err = _refusal(c)
    assert err.field == "records.0.time_s" and "strictly increasing" in str(err)


def test_refused_mismatched_lengths() -> None:
    c = _columns()
    c["heading_deg"] = c["heading_deg"][:-1]
    err = _refusal(c)
    assert err.field == "records.0.heading_deg" and "mismatched lengths" in str(err)


def test_refused_too_short() -> None:
    err = _refusal(_columns(records.MIN_SAMPLES - 1))
    assert err.field == "records.0.time_s" and str(records.MIN_SAMPLES) in str(err)


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf])
def test_refused_nan_or_inf(value: float) -> None:
    c = _columns()
    c["heading_deg"][3] = value
    err = _refusal(c)
    assert err.field == "records.0.heading_deg" and "finite" in str(err)


def test_refused_rudder_beyond_the_ship_limit() -> None:
    c = _columns()
    limit = NAVAL.table.published["delta_max"]
    c["rudder_deg"][-1] = limit + 1.0
    err = _refusal(c, rudder_limit_deg=limit)
    assert err.field == "records.0.rudder_deg" and "delta_max" in str(err)
    records.check_record(_columns(), "r", "records.0", rudder_limit_deg=limit)  # 10 deg: accepted


def test_refused_unknown_column_and_noise_of_a_missing_channel() -> None:
    c = _columns()
    c["heading_rad"] = c["heading_deg"]
    err = _refusal(c)
    assert err.field == "records.0.heading_rad" and "time_s" in str(err)
    err = _refusal(_columns(), noise={"heel_deg": 0.1})
    assert err.field == "records.0.noise.heel_deg"
    err = _refusal(_columns(), noise={"heading_deg": 0.0})
    assert err.field == "records.0.noise.heading_deg"


def test_csv_refusals_name_the_csv_field() -> None:
    with pytest.raises(IdentificationError) as info:
        records.parse_csv("time_s,rudder_deg\n0,0\n1\n", "records.1.csv")
    assert info.value.field == "records.1.csv" and "row 3" in str(info.value)
    with pytest.raises(IdentificationError) as info:
        records.parse_csv("time_s,rudder_deg\n0,abc\n", "records.1.csv")
    assert info.value.field == "records.1.csv" and "rudder_deg" in str(info.value)
    cols = records.parse_csv("time_s,heading_deg\n" + "".join(f"{i},{i}\n" for i in range(20)), "x.csv")
    with pytest.raises(IdentificationError) as info:
        records.check_record(cols, "r", "records.1", csv_field="records.1.csv")
    assert info.value.field == "records.1.csv" and "rudder_deg" in str(info.value)


def test_csv_and_arrays_read_the_same() -> None:
    c = _columns()
    text = "time_s,rudder_deg,heading_deg\n" + "".join(
        f"{t!r},{d!r},{h!r}\n" for t, d, h in zip(c["time_s"], c["rudder_deg"], c["heading_deg"], strict=True)
    )
    a = records.check_record(c, "r", "records.0")
    b = records.check_record(records.parse_csv(text, "records.0.csv"), "r", "records.0")
    assert a.sha256 == b.sha256
    np.testing.assert_array_equal(a.channels["heading_deg"], b.channels["heading_deg"])


@pytest.mark.parametrize(
    ("names", "field", "words"),
    [
        (["N_nope"], "parameters.0", "unknown parameter"),
        (["N_|u|r", "L_pp"], "parameters.1", "not used"),
        (["m"], "parameters.0", "derived"),
        (["N_v|v|"], "parameters.0", "is 0"),
        (["N_|u|r", "N_|u|r"], "parameters.1", "twice"),
        ([], "parameters", "at least one"),
    ],
)
def test_refused_parameters(names: list[str], field: str, words: str) -> None:
    rec = records.check_record(_columns(), "r", "records.0")
    with pytest.raises(IdentificationError) as info:
        identify.plan(NAVAL, [rec], (), names)
    assert info.value.field == field and words in str(info.value)


def test_refused_more_parameters_than_the_records_determine() -> None:
    """A record that never excites a state cannot determine what acts on it: a straight run (the rudder
    at 0) leaves every sway and yaw coefficient without effect."""
    c = _columns()
    c["rudder_deg"] = [0.0] * len(c["time_s"])
    c["heading_deg"] = [0.0] * len(c["time_s"])
    rec = records.check_record(c, "straight", "records.0")
    with pytest.raises(IdentificationError) as info:
        identify.identify(identify.plan(NAVAL, [rec], (), ["N_|u|r", "Y_|u|v"]))
    assert info.value.field.startswith("parameters") and "cannot determine" in str(info.value)


def test_refused_more_parameters_than_measured_values() -> None:
    rec = records.check_record(_columns(records.MIN_SAMPLES), "short", "records.0")
    names = ["N_|u|r", "Y_|u|v", "N_|u|v", "Y_ur", "N_r|r|", "N_r|v|", "Y_v|v|", "Y_v|r|", "K_|u|v", "K_ur"]
    with pytest.raises(IdentificationError) as info:
        identify.identify(identify.plan(NAVAL, [rec], (), names))
    assert info.value.field == "parameters" and "determine at most" in str(info.value)


def test_refused_record_too_long_for_the_published_limits() -> None:
    n = 400
    c = {
        "time_s": [i * 20.0 for i in range(n)],  # 7980 s > 7200 s
        "rudder_deg": [0.0] * n,
        "heading_deg": [0.0] * n,
    }
    rec = records.check_record(c, "long", "records.0")
    with pytest.raises(IdentificationError) as info:
        identify.plan(NAVAL, [rec], (), ["N_|u|r"])
    assert info.value.field == "records.0.time_s" and f"{work.LIMITS.max_duration_s:g}" in str(info.value)


def test_refused_whole_identification_too_large() -> None:
    """Each record within the per-run limits, but the fit's worst-case work beyond the published total."""
    cols = twin.truth_columns(commands.ZigZag(20 * math.pi / 180, 20 * math.pi / 180), duration=3000.0)
    recs = [records.check_record(cols, f"zz{i}", f"records.{i}") for i in range(estimate.MAX_RECORDS)]
    with pytest.raises(IdentificationError) as info:
        identify.plan(NAVAL, recs, (), [*NAMES, "N_r|r|", "N_r|v|", "Y_v|v|", "Y_v|r|"], starts=4)
    assert info.value.field == "records" and "RK4 steps" in str(info.value)


def test_refused_settings() -> None:
    rec = records.check_record(_columns(), "r", "records.0")
    with pytest.raises(IdentificationError) as info:
        identify.plan(NAVAL, [], (), NAMES)
    assert info.value.field == "records"
    with pytest.raises(IdentificationError) as info:
        identify.plan(NAVAL, [rec], (), NAMES, starts=estimate.MAX_STARTS + 1)
    assert info.value.field == "starts"
    with pytest.raises(IdentificationError) as info:
        identify.plan(NAVAL, [rec], (), NAMES, speed=-1.0)
    assert info.value.field == "initial_speed_m_s"


def test_refused_speed_below_the_ship_minimum_names_where_it_came_from() -> None:
    rec = records.check_record(_columns(), "r", "records.0")
    with pytest.raises(IdentificationError) as info:
        identify.plan(NAVAL, [rec], (), ["N_|u|r"], speed=1e-310)
    assert info.value.field == "initial_speed_m_s" and "at least 1.6 m/s" in str(info.value)
    slow = {**_columns(), "speed_m_s": [0.5] * 40}
    rec = records.check_record(slow, "r", "records.0")
    with pytest.raises(IdentificationError) as info:
        identify.plan(NAVAL, [rec], (), ["N_|u|r"])
    assert info.value.field == "records.0.speed_m_s"


def test_a_yaw_only_model_is_identified_when_its_parameters_are_named() -> None:
    """A Nomoto ship has no sway, so the sensitivity measure that chooses the parameters is not defined:
    null parameters are refused saying so; K named is recovered from the ship's own zig-zag."""
    vessel = get_vessel("nomoto_tanker")
    r = simulate.simulate(vessel, twin.ZIGZAG_10, duration=600.0, sample_time=0.5, scales={"K": 1.2})
    cols = {
        "time_s": r.time,
        "rudder_deg": r.series["delta"] / twin.DEG,
        "heading_deg": r.series["psi"] / twin.DEG,
    }
    rec = records.check_record(cols, "zz", "records.0")
    with pytest.raises(IdentificationError) as info:
        identify.identify(identify.plan(vessel, [rec], (), None))
    assert info.value.field == "parameters" and "name the parameters" in str(info.value)
    res = identify.identify(identify.plan(vessel, [rec], (), ["K"]))
    (e,) = res.estimates
    assert e.scale == pytest.approx(1.2, rel=1e-3)
