"""Planted defects (``reference_solver.faults``): each changes a short run; the control changes nothing."""

import numpy as np
import pytest

from reference_solver import (
    FluidParticles,
    MovingBody,
    Probes,
    Setup,
    SolverConfig,
    WallParticles,
    fluid_block,
    rectangle_body,
    run,
    tank_walls,
)
from reference_solver.faults import FAULTS, not_applicable, plant_fault

DX = 0.04
T_END = 0.06


def _setup():
    """A collapsing column beside a gate that rises from t = 0, with water on both of its faces: every planted
    defect has something to act on (gravity, walls, a moving body and its two faces, density diffusion,
    pressure gradients)."""
    blocks = [fluid_block((0.0, 0.0), (0.2, 0.32), DX), fluid_block((0.4, 0.0), (0.2, 0.2), DX)]
    blocks.append(fluid_block((0.64, 0.0), (0.16, 0.08), DX))
    fx, fy = (np.concatenate(parts) for parts in zip(*blocks, strict=True))
    wx, wy, _, _ = tank_walls((0.0, 0.0), (0.8, 0.5), DX, 3)
    bx, by = rectangle_body((0.6, 0.04), (0.04, 0.3), DX)
    gate = MovingBody("gate", bx, by, [0.0, T_END], [0.0, 0.0], [0.0, 0.03], DX)
    return Setup(FluidParticles(fx, fy), WallParticles(wx, wy), (gate,))


def _config():
    return SolverConfig(
        dx=DX,
        c0=25.0,
        t_end=T_END,
        output_dt=0.02,
        alpha=0.05,
        delta_sph="fourtakas",
        snapshot_times=(T_END,),
    )


def _final_state(config):
    return _final_state_of(_setup(), config)


@pytest.fixture(scope="module")
def control():
    return _final_state(_config())


def test_the_control_is_the_unfaulted_solver(control):
    planted = plant_fault(_config(), "none")
    assert planted.faults.name == "none"
    np.testing.assert_array_equal(_final_state(planted), control)


def _channel_setup():
    """A channel periodic in x between free-slip walls, with a viscous, swirling start: what the defects of
    the periodic seam, the free-slip ghost and the Morris term need (and the slip swap acts on)."""
    n = int(round(0.4 / DX))
    fx, fy = fluid_block((0.0, 0.0), (0.4, 0.2), DX)
    vy = 0.3 * np.sin(2 * np.pi * fx / 0.4) * np.sin(np.pi * fy / 0.2)
    cols = (np.arange(n) + 0.5) * DX
    rows = [-(k + 0.5) * DX for k in range(3)] + [0.2 + (k + 0.5) * DX for k in range(3)]
    wx = np.tile(cols, len(rows))
    wy = np.repeat(rows, n)
    return Setup(FluidParticles(fx, fy, vy=vy), WallParticles(wx, wy))


def _channel_config():
    return SolverConfig(
        dx=DX,
        c0=10.0,
        t_end=T_END,
        output_dt=0.02,
        alpha=0.05,
        gravity=(0.0, 0.0),
        body_force=(2.0, 0.0),
        viscosity=2e-3,
        wall_slip="free_slip",
        periodic=(True, False),
        domain=(0.0, 0.4, -0.3, 0.5),
        snapshot_times=(T_END,),
    )


def _final_state_of(setup, config):
    result = run(setup, config, Probes())
    assert result.stop_reason == "t_end"
    s = result.snapshots
    return np.stack([s.x[-1], s.y[-1], s.vx[-1], s.vy[-1], s.rho[-1], s.p[-1]])


@pytest.fixture(scope="module")
def channel_control():
    return _final_state_of(_channel_setup(), _channel_config())


#: A factor on W cancels wherever this scheme evaluates W: only Shepard-normalised ratios use it (the Adami
#: wall state sum p W / sum W, the shift's W / W(dx)); density comes from the continuity equation.
BLIND_BY_CONSTRUCTION = {"kernel_w_x1.05"}


#: Defects that only set a physical option of the config (density diffusion off, a larger viscosity), each a
#: pair loop of its own to compile cold: that such a setting changes a run is the physics tests' business
#: (test_solver_physics, test_solver_capabilities), so they run in the slow tier only.
CONFIG_SETTINGS = {"delta_sph_off", "viscosity_1e-2"}


@pytest.mark.parametrize(
    "name",
    [
        pytest.param(name, marks=pytest.mark.slow) if name in CONFIG_SETTINGS else name
        for name in sorted(set(FAULTS) - {"none"} - BLIND_BY_CONSTRUCTION)
    ],
)
def test_each_fault_changes_the_run(name, control, channel_control):
    """Each defect changes a run it applies to far above round-off (the column-and-gate set-up, or the
    periodic free-slip channel for the defects that need periodicity, free slip or viscosity)."""
    planted = plant_fault(_config(), name)
    assert planted.faults.name == name
    setup, config, reference = _setup(), _config(), control
    if not_applicable(name, config, setup):
        setup, config, reference = _channel_setup(), _channel_config(), channel_control
        planted = plant_fault(config, name)
    assert not not_applicable(name, config, setup), name
    assert planted != config
    state = _final_state_of(setup, planted)
    change = np.max(np.abs(state - reference), axis=1) / np.max(np.abs(reference), axis=1)
    # far above round-off in at least one field (position, velocity, density or pressure)
    assert np.max(change) > 1e-6, f"{name}: relative change {change}"


def test_the_channel_control_is_the_unfaulted_solver(channel_control):
    planted = plant_fault(_channel_config(), "none")
    np.testing.assert_array_equal(_final_state_of(_channel_setup(), planted), channel_control)


def test_a_factor_on_w_alone_cancels(control):
    """The kernel-normalisation defect is blind by construction in this scheme: the run moves by round-off
    only. A use of W outside a normalised ratio (a density summation) would fail this test."""
    state = _final_state_of(_setup(), plant_fault(_config(), "kernel_w_x1.05"))
    change = np.max(np.abs(state - control), axis=1) / np.max(np.abs(control), axis=1)
    assert np.max(change) < 1e-9, change


@pytest.mark.parametrize(
    ("name", "setup", "config", "why"),
    [
        ("gate_lag", lambda: Setup(FluidParticles([0.0], [0.0])), _config, "no moving body"),
        ("periodic_seam", _setup, _config, "not periodic"),
        ("free_slip_unmirrored", _setup, _config, "no_slip walls, no free slip"),
        ("morris_half", _setup, _config, "no physical viscosity"),
        ("wall_pressure_no_gravity", lambda: Setup(FluidParticles([0.0], [0.0])), _config, "no walls"),
        ("hydrostatic_start_off", _channel_setup, _channel_config, "no gravity"),
        ("gravity_plus5", _channel_setup, _channel_config, "no gravity"),
    ],
)
def test_a_fault_names_what_it_needs(name, setup, config, why):
    assert why in not_applicable(name, config(), setup())


def test_the_hydrostatic_start_defect_needs_the_solvers_own_start():
    given = Setup(FluidParticles([0.0], [0.0], rho=[1000.0]))
    assert "initial density" in not_applicable("hydrostatic_start_off", _config(), given)


def test_a_fault_is_a_config_value_not_a_case_option():
    from validation.case import CASES_DIR, load_case
    from validation.solvers.reference_sph import apply_overrides

    case = load_case(CASES_DIR / "dam_break.yaml")
    with pytest.raises(ValueError, match="fault"):
        apply_overrides(case.numerics, {"fault": "dt_x1.5"})


def test_unknown_fault_is_refused():
    with pytest.raises(ValueError, match="unknown fault 'gravity_x2'"):
        plant_fault(_config(), "gravity_x2")
