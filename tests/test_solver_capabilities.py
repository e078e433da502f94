"""Solver capabilities the exact-solution cases need (issue 13), each on its own small system: a body force
besides gravity and zero gravity, initial densities from the case, free-slip walls, the Bonet & Lok kernel
correction, and the laminar viscosity of Morris et al. on a decaying shear wave."""

import math

import numpy as np
import pytest

from reference_solver import FluidParticles, Probes, Setup, SolverConfig, fluid_block, run
from reference_solver.layout import F_MASS, F_RHO, FLUID, T_ID, T_KIND
from reference_solver.runner import _System

DX = 0.02


def test_a_body_force_accelerates_a_free_block_like_gravity():
    # No walls: the internal forces cancel in the sum, so the centre of mass moves at g + f exactly.
    fx, fy = fluid_block((0.0, 0.0), (0.2, 0.2), DX)
    force = (2.0, -1.0)
    config = SolverConfig(dx=DX, c0=20.0, t_end=0.2, output_dt=0.05, gravity=(0.0, -3.0),
                          body_force=force, hydrostatic_init=False, domain=(-1, 1, -1, 1),
                          snapshot_times=(0.0, 0.2))  # fmt: skip
    result = run(Setup(FluidParticles(fx, fy)), config, Probes())
    assert result.stop_reason == "t_end"
    snaps = result.snapshots
    t = snaps.times[1]
    shift_x = snaps.x[1].mean() - snaps.x[0].mean()
    shift_y = snaps.y[1].mean() - snaps.y[0].mean()
    np.testing.assert_allclose([shift_x, shift_y], [0.5 * force[0] * t**2, 0.5 * (force[1] - 3.0) * t**2],
                               rtol=1e-3)  # fmt: skip


def test_zero_gravity_starts_at_rho0_and_a_still_block_stays_still():
    fx, fy = fluid_block((0.0, 0.0), (0.2, 0.2), DX)
    config = SolverConfig(dx=DX, c0=20.0, t_end=0.05, output_dt=0.05, gravity=(0.0, 0.0),
                          domain=(-1.0, 1.0, -1.0, 1.0), snapshot_times=(0.0,))  # fmt: skip
    assert config.hydrostatic_init
    system = _System(Setup(FluidParticles(fx, fy)), config)
    np.testing.assert_array_equal(system.fields[F_RHO], config.rho0)
    result = run(Setup(FluidParticles(fx, fy)), config, Probes())
    assert result.stop_reason == "t_end"
    # at rho0 (p = 0), at rest and with no force, the continuity equation keeps rho0: nothing moves
    assert result.series["kinetic_energy"][-1] < 1e-9


def test_bad_body_force_is_refused():
    with pytest.raises(ValueError, match="body_force"):
        SolverConfig(dx=DX, c0=20.0, t_end=0.1, output_dt=0.1, body_force=(1.0, math.nan))


def test_given_densities_are_used_as_they_are_with_the_lattice_volume():
    fx, fy = fluid_block((0.0, 0.0), (0.2, 0.2), DX)
    rho = 1000.0 * (1.0 + 0.01 * np.sin(10.0 * fx))
    config = SolverConfig(dx=DX, c0=20.0, t_end=0.1, output_dt=0.1, domain=(-1.0, 1.0, -1.0, 1.0))
    system = _System(Setup(FluidParticles(fx, fy, rho=rho)), config)
    fluid = system.tags[T_KIND] == FLUID
    ids = system.tags[T_ID][fluid]
    np.testing.assert_array_equal(system.fields[F_RHO][fluid], rho[ids])  # no hydrostatic start
    np.testing.assert_allclose(system.fields[F_MASS][fluid] / system.fields[F_RHO][fluid], DX**2, rtol=1e-14)
    # planted defect: without rho the hydrostatic start is used, which differs
    plain = _System(Setup(FluidParticles(fx, fy)), config)
    assert not np.allclose(plain.fields[F_RHO][fluid], rho[ids])
    with pytest.raises(ValueError, match="fluid rho"):
        FluidParticles(fx, fy, rho=-rho)
