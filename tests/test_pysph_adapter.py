"""The PySPH adapter: the suite's cases built and run in PySPH (tests marked ``peers`` need PySPH)."""

import sys

import numpy as np
import pytest

from validation.adapters.pysph_adapter import UNAVAILABLE, PySPHAdapter, differences, simulate
from validation.case import CASES_DIR, load_case
from validation.results import check_results


def _case(name):
    return load_case(CASES_DIR / f"{name}.yaml")


def test_unavailable_without_pysph(monkeypatch):
    monkeypatch.setitem(sys.modules, "pysph", None)
    assert PySPHAdapter().available() == (False, UNAVAILABLE)


def test_differences_name_the_density_diffusion_and_integrator():
    case = _case("dam_break")
    diffs = differences(case, case.numerics)
    assert any("Fourtakas" in d for d in diffs) and any("EPEC" in d for d in diffs)


@pytest.mark.peers
def test_hydrostatic_tank_stays_hydrostatic():
    case = _case("hydrostatic_tank")
    out = PySPHAdapter().run(case, dx=0.1, t_end=0.3, overrides={}, case_sha256="x")
    ds = out.results
    assert check_results(ds) == []
    assert ds.attrs["stop_reason"] == "t_end" and "Molteni" in ds.attrs["differences"]
    assert np.allclose(ds["mass"], ds["mass"][0], rtol=1e-12)
    p = ds["pressure"].isel(time=-1).sel(probe=["y0.20", "y0.40", "y0.60"]).values
    exact = 1000.0 * 9.81 * (0.9 - np.array([0.2, 0.4, 0.6]))
    assert np.allclose(p, exact, rtol=0.15)
    snaps = out.snapshots
    assert set(np.unique(snaps["kind"].values)) == {0, 1}
    assert snaps.sizes["particle"] == ds.attrs["n_particles"]


@pytest.mark.peers
def test_dam_break_front_advances():
    case = _case("dam_break")
    res = simulate(case, 0.1, 0.2)
    assert res.stop_reason == "t_end"
    assert res.series["front_position"][-1] > res.series["front_position"][0] + 0.1
    assert res.series["kinetic_energy"][-1] > 0.0


@pytest.mark.peers
def test_collapsing_time_step_stops_with_a_reason():
    case = _case("dam_break")
    res = simulate(case, 0.1, 0.2, {"health": {"dt_floor": 1.0}})
    assert res.stop_reason.startswith("time step collapsed")
    assert res.time.size >= 1 and res.time[-1] < 0.2


def _fake_pysph_arrays(case, dx):
    """PySPH-like particle arrays (attributes x, y, u, v, m, rho, p) of the case's particles, still water."""
    from types import SimpleNamespace

    from validation.adapters.reference_sph import build_setup

    setup = build_setup(case, dx)
    arrays = []
    for x, y in [(setup.fluid.x, setup.fluid.y), (setup.walls.x, setup.walls.y)]:
        n = x.size
        arrays.append(
            SimpleNamespace(
                x=x, y=y, u=np.zeros(n), v=np.zeros(n), m=np.full(n, 1000.0 * dx * dx),
                rho=np.full(n, 1000.0), p=np.zeros(n), get_number_of_particles=lambda n=n: n,
            )
        )  # fmt: skip
    kind = np.concatenate([np.zeros(setup.fluid.x.size), np.ones(setup.walls.x.size)]).astype(np.int64)
    return arrays, kind


def test_sampler_reads_wall_pressure_near_walls_like_the_reference():
    """The adapter samples with the reference's ProbeSampler over fluid AND walls: the pressure of a probe
    on the bed moves with the wall pressure, and equals the reference sampler's on the same particles."""
    from reference_solver.kernels import KERNEL_IDS, KERNEL_RADIUS
    from reference_solver.probes import ProbeSampler, probe_arrays
    from validation.adapters.pysph_adapter import _Sampler
    from validation.adapters.reference_sph import build_probes

    case = _case("hydrostatic_tank")
    dx = 0.1
    arrays, kind = _fake_pysph_arrays(case, dx)
    sampler = _Sampler(case, case.numerics, dx, arrays, kind)
    fluid_p = np.full(arrays[0].x.size, 1000.0)
    dry_walls = sampler.sample(arrays, fluid_p)
    arrays[1].p[:] = 5000.0
    wet_walls = sampler.sample(arrays, fluid_p)
    bed = [q.name for q in case.probes.points].index("bottom")
    assert dry_walls["probe_valid"][bed] == 1.0
    assert wet_walls["pressure"][bed] > dry_walls["pressure"][bed] + 100.0

    stacked = [np.concatenate([getattr(a, k) for a in arrays]) for k in ("x", "y", "u", "v", "rho", "p", "m")]
    stacked[5][: fluid_p.size] = fluid_p
    fields, tags = probe_arrays(*stacked, kind)
    h = case.numerics.h_over_dx * dx
    ref = ProbeSampler(
        build_probes(case),
        fields,
        tags,
        dx,
        h,
        KERNEL_RADIUS[case.numerics.kernel] * h,
        KERNEL_IDS[case.numerics.kernel],
        2,
        (0.0, -case.gravity),
    ).sample(fields, tags)
    np.testing.assert_array_equal(ref["pressure"], wet_walls["pressure"])
    np.testing.assert_array_equal(ref["probe_valid"], wet_walls["probe_valid"])
