"""Every reference kind is one class with an evaluator; evaluators compute their metric and say n/a when
a condition the kind declares holds."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from validation.case import load_case
from validation.checks.base import FAIL, NOT_APPLICABLE, PASS, CheckContext, CheckSpec, evaluate
from validation.checks.kinds import KINDS, REFERENCE_KINDS
from validation.results.format import build_results
from validation.theory.hydrostatic import tait_hydrostatic_pressure


def test_every_kind_has_its_own_evaluator_and_summary():
    for kind in KINDS:
        assert kind.evaluate is not CheckSpec.evaluate, kind
        assert kind.SUMMARY, kind
    assert len(REFERENCE_KINDS) == len(KINDS)


def _hydrostatic(case, bias: float, valid: float = 1.0):
    t = np.arange(0.0, 2.001, 0.01)
    ys = np.array([p.y for p in case.probes.points])
    # the still Tait column the hydrostatic kinds compare with (docs/still_water.md), off by ``bias``
    p = tait_hydrostatic_pressure(ys, 0.9, case.c0, case.fluid.eos.gamma) * (1.0 + bias)
    ke = 1e-6 * np.exp(-t)
    levels = np.full((t.size, len(case.probes.gauges)), 0.9)
    return build_results(
        time=t,
        series={
            "pressure": np.tile(p, (t.size, 1)),
            "probe_valid": np.full((t.size, ys.size), valid),
            "kinetic_energy": ke,
            "mass": np.full(t.size, 1800.0),
            "water_level": levels,
        },
        gauges=[(g.name, g.x) for g in case.probes.gauges],
        probes=[(q.name, q.x, q.y) for q in case.probes.points],
        attrs={"stop_reason": "t_end"},
    )


@pytest.fixture
def tank():
    return load_case("cases/hydrostatic_tank.yaml")


def _check(case, name):
    return next(c for c in case.references if c.name == name)


def test_pressure_profile_metric_equals_the_bias(tank):
    ctx = CheckContext(tank, "reference_sph", 0.025, _hydrostatic(tank, bias=0.005))
    res = evaluate(ctx, _check(tank, "pressure_profile"))
    assert res.verdict == PASS and res.value == pytest.approx(0.005, rel=1e-9)
    ctx = CheckContext(tank, "reference_sph", 0.025, _hydrostatic(tank, bias=0.05))
    res = evaluate(ctx, _check(tank, "pressure_profile"))
    assert res.verdict == FAIL and res.value == pytest.approx(0.05, rel=1e-9)


def test_bottom_pressure_reads_its_named_probe(tank):
    ctx = CheckContext(tank, "reference_sph", 0.025, _hydrostatic(tank, bias=0.005))
    res = evaluate(ctx, _check(tank, "bottom_pressure"))
    assert res.value == pytest.approx(0.005, rel=1e-9) and res.verdict == PASS


def test_missing_observable_and_snapshots_are_not_applicable(tank):
    ds = _hydrostatic(tank, 0.0).drop_vars("kinetic_energy")
    ctx = CheckContext(tank, "swe_fipy", 0.025, ds)
    assert evaluate(ctx, _check(tank, "at_rest")).verdict == NOT_APPLICABLE
    assert evaluate(ctx, _check(tank, "contained")).verdict == NOT_APPLICABLE


def test_ritter_bound_uses_only_its_validity_window():
    case = load_case("cases/dam_break.yaml")
    t = np.arange(0.0, 1.0, 0.01)
    c0 = math.sqrt(9.81 * 2.0)
    front = 1.0 + 0.9 * 2.0 * c0 * t  # 90 % of Ritter's speed while valid ...
    front[t > 0.3] = 10.0  # ... and nonsense after the rarefaction has reached the wall
    ds = build_results(time=t, series={"front_position": front}, attrs={"stop_reason": "t_end"})
    res = evaluate(CheckContext(case, "reference_sph", 0.025, ds), _check(case, "front_ritter_bound"))
    assert res.verdict == PASS and res.value == pytest.approx(0.9)


def test_equalisation_never_reached_fails_with_infinite_metric():
    case = load_case("cases/gate_transfer.yaml")
    t = np.arange(0.0, 10.0, 0.02)
    vol = np.column_stack([np.full(t.size, 1.0), np.zeros(t.size)])
    ds = build_results(
        time=t,
        series={"fluid_volume": vol},
        regions=[(r.name, r.x_min, r.x_max) for r in case.probes.regions],
        attrs={"stop_reason": "t_end"},
    )
    res = evaluate(CheckContext(case, "reference_sph", 0.02, ds), _check(case, "equalisation_time"))
    assert res.verdict == FAIL and res.value == math.inf


def _bed_velocity(case, spec, factor: float):
    t = np.round(np.arange(0.0, 1.0 + 1e-9, 0.01), 10)
    probes = [(p.name, p.x, p.y) for p in case.probes.points]
    u = np.column_stack([spec.velocity(case, x, t) * factor for _, x, _ in probes])
    return build_results(
        time=t,
        series={"velocity_x": u, "probe_valid": np.ones_like(u)},
        probes=probes,
        attrs={"stop_reason": "t_end"},
    )


def test_bed_velocity_against_ritter_passes_the_exact_fan_and_catches_a_slow_one():
    case = load_case("cases/dam_break.yaml")
    spec = _check(case, "bed_velocity_ritter")
    exact = evaluate(CheckContext(case, "reference_sph", 0.025, _bed_velocity(case, spec, 1.0)), spec)
    assert exact.verdict == PASS and exact.value < 1e-12
    slow = evaluate(CheckContext(case, "reference_sph", 0.025, _bed_velocity(case, spec, 0.8)), spec)
    assert slow.verdict == FAIL and slow.value == pytest.approx(0.2, rel=1e-9)


def test_ritter_velocity_is_the_fan_formula():
    case = load_case("cases/dam_break.yaml")
    spec = _check(case, "bed_velocity_ritter")
    c0 = math.sqrt(9.81 * 2.0)
    x, t = 1.5, 0.3  # x' = 0.5 m from the dam at x = 1 m
    assert spec.velocity(case, x, np.array([t]))[0] == pytest.approx(2.0 / 3.0 * (0.5 / t + c0))


def test_flatness_catches_a_tilted_surface(tank):
    spec = _check(tank, "flat_surface")
    flat = evaluate(CheckContext(tank, "reference_sph", 0.025, _hydrostatic(tank, 0.0)), spec)
    assert flat.verdict == PASS and flat.value == 0.0
    tilted = _hydrostatic(tank, 0.0)
    tilted["water_level"].values[:, 0] += 0.018  # 2 % of H at one gauge
    res = evaluate(CheckContext(tank, "reference_sph", 0.025, tilted), spec)
    assert res.verdict == FAIL and res.value == pytest.approx(0.02)


def test_containment_catches_a_particle_through_the_floor(tank):
    from validation.results.format import build_snapshots

    n = 50
    x = np.linspace(0.1, 1.9, n)
    y = np.full(n, 0.3)
    fields = {"x": np.tile(x, (2, 1)), "y": np.vstack([y, y]), "vx": np.zeros((2, n)), "vy": np.zeros((2, n))}
    fields |= {"rho": np.full((2, n), 1000.0), "p": np.zeros((2, n))}
    inside = build_snapshots(times=np.array([0.0, 1.0]), fields=fields, kind=np.zeros(n, dtype=np.int8))
    spec = _check(tank, "contained")
    ds = _hydrostatic(tank, 0.0)
    assert evaluate(CheckContext(tank, "reference_sph", 0.025, ds, inside), spec).verdict == PASS
    fields["y"] = np.vstack([y, np.where(np.arange(n) == 7, -0.05, y)])
    leaked = build_snapshots(times=np.array([0.0, 1.0]), fields=fields, kind=np.zeros(n, dtype=np.int8))
    res = evaluate(CheckContext(tank, "reference_sph", 0.025, ds, leaked), spec)
    assert res.verdict == FAIL and res.value == pytest.approx(1 / (2 * n))


def test_energy_bound_catches_energy_from_nowhere():
    case = load_case("cases/gate_transfer.yaml")
    spec = _check(case, "energy_bound")
    d_pe = spec.transfer_state(case).energy_released
    t = np.arange(0.0, 10.0, 0.02)
    for peak, verdict in ((0.5 * d_pe, PASS), (1.2 * d_pe, FAIL)):
        ke = peak * np.exp(-((t - 2.0) ** 2))
        ds = build_results(time=t, series={"kinetic_energy": ke}, attrs={"stop_reason": "t_end"})
        res = evaluate(CheckContext(case, "reference_sph", 0.02, ds), spec)
        assert res.verdict == verdict and res.value == pytest.approx(peak / d_pe)


def test_at_rest_catches_spurious_currents(tank):
    spec = _check(tank, "at_rest")
    quiet = _hydrostatic(tank, 0.0)
    assert evaluate(CheckContext(tank, "reference_sph", 0.025, quiet), spec).verdict == PASS
    noisy = quiet.copy(deep=True)
    noisy["kinetic_energy"].values[:] = 1e-3 * 1800.0 * 9.81 * 0.9
    res = evaluate(CheckContext(tank, "reference_sph", 0.025, noisy), spec)
    assert res.verdict == FAIL and res.value == pytest.approx(1e-3)


def _levels(case, t, values):
    gauges = [(g.name, g.x) for g in case.probes.gauges]
    return build_results(
        time=t, series={"water_level": values}, gauges=gauges, attrs={"stop_reason": "t_end"}
    )


def test_ritter_depth_passes_the_fan_and_catches_a_deep_one():
    case = load_case("cases/dam_break.yaml")
    spec = _check(case, "levels_ritter")
    t = np.round(np.arange(0.0, 1.0 + 1e-9, 0.01), 10)
    h = np.array([[spec.depth(case, g.x, float(s)) for g in case.probes.gauges] for s in t])
    exact = evaluate(CheckContext(case, "reference_sph", 0.025, _levels(case, t, h)), spec)
    assert exact.verdict == PASS and exact.value < 1e-12
    deep = evaluate(CheckContext(case, "reference_sph", 0.025, _levels(case, t, 1.5 * h)), spec)
    assert deep.verdict == FAIL and deep.value == pytest.approx(0.5)


def test_swe_levels_compare_with_the_peer_run():
    case = load_case("cases/dam_break.yaml")
    spec = _check(case, "levels_swe")
    t = np.round(np.arange(0.0, 2.5 + 1e-9, 0.01), 10)
    h = 0.2 + 0.1 * np.sin(np.outer(t, np.arange(1, len(case.probes.gauges) + 1)))
    peer = {"swe_fipy": _levels(case, t, h)}
    same = evaluate(CheckContext(case, "reference_sph", 0.025, _levels(case, t, h), peers=peer), spec)
    assert same.verdict == PASS and same.value < 1e-12
    off = evaluate(CheckContext(case, "reference_sph", 0.025, _levels(case, t, 1.4 * h), peers=peer), spec)
    assert off.verdict == FAIL and off.value == pytest.approx(0.4)
    alone = evaluate(CheckContext(case, "reference_sph", 0.025, _levels(case, t, h)), spec)
    assert alone.verdict == NOT_APPLICABLE


def test_lumped_levels_pass_the_ode_and_catch_a_slow_transfer():
    case = load_case("cases/gate_transfer.yaml")
    spec = _check(case, "levels_lumped")
    ode = spec.lumped_model(case, 10.0, case.probes.output_dt)
    regions = [(r.name, r.x_min, r.x_max) for r in case.probes.regions]
    for slow, verdict in ((0.0, PASS), (1.0, FAIL)):
        t = ode.time
        h_a = np.interp(t - slow, ode.time, ode.h_a)  # the transfer lagged by a second
        h_b = np.interp(t - slow, ode.time, ode.h_b)
        vol = np.column_stack([h_a * 1.0, h_b * 3.0])
        ds = build_results(
            time=t, series={"fluid_volume": vol}, regions=regions, attrs={"stop_reason": "t_end"}
        )
        res = evaluate(CheckContext(case, "reference_sph", 0.02, ds), spec)
        assert res.verdict == verdict, res


def test_the_lumped_solution_is_solved_once_per_input_and_follows_the_gate():
    from validation.case import parse_case

    text = Path("cases/gate_transfer.yaml").read_text(encoding="utf-8")
    case = parse_case(text, "cases/gate_transfer.yaml")
    spec = _check(case, "levels_lumped")
    first = spec.lumped_model(case, 3.0, case.probes.output_dt)
    assert spec.lumped_model(parse_case(text), 3.0, case.probes.output_dt) is first
    with pytest.raises(ValueError, match="read-only"):
        first.h_a[0] = 0.0
    # a gate lifted at half the speed is another input: another solution, a slower transfer
    assert "      - [0.6, 0.0, 0.6]\n" in text
    slower = parse_case(text.replace("      - [0.6, 0.0, 0.6]\n", "      - [1.2, 0.0, 0.6]\n"))
    late = spec.lumped_model(slower, 3.0, case.probes.output_dt)
    assert late is not first
    k = int(np.searchsorted(first.time, 0.6))
    assert late.h_a[k] > first.h_a[k] + 1e-3


def test_martin_moyce_passes_the_experiment_and_catches_a_fast_front():
    from validation.theory.martin_moyce import load_surge_front, to_dimensional

    case = load_case("cases/dam_break.yaml")
    spec = _check(case, "front_martin_moyce")
    mm = load_surge_front()
    t_mm, x_mm = to_dimensional(mm["T"].values, mm["Z"].values, 1.0, case.gravity)
    t = np.round(np.arange(0.0, 2.5 + 1e-9, 0.01), 10)
    front = np.interp(t, np.concatenate([[0.0], t_mm]), np.concatenate([[1.0], x_mm]))
    for scale, verdict in ((1.0, PASS), (1.6, FAIL)):
        ds = build_results(time=t, series={"front_position": scale * front}, attrs={"stop_reason": "t_end"})
        res = evaluate(CheckContext(case, "reference_sph", 0.025, ds), spec)
        assert res.verdict == verdict, res
    assert (
        evaluate(
            CheckContext(
                case,
                "reference_sph",
                0.025,
                build_results(time=t, series={"front_position": front}, attrs={"stop_reason": "t_end"}),
            ),
            spec,
        ).value
        < 0.01
    )
