# Still water in a closed tank must stay still: the basic test of a free-surface SPH solver's walls,
# equation of state and hydrostatic initialisation. After Adami, Hu & Adams (2012), J. Comput. Phys. 231,
# 7057-7075, section 6 (hydrostatic water column).
name: hydrostatic_tank
description: >-
  A tank 2 m wide holding water 0.9 m deep at rest under gravity, run to 2 s. The pressure must follow
  the hydrostatic profile of its Tait EOS, the kinetic energy must decay to rest, the surface must stay
  flat and no particle may leave the tank.
dimension: 2
gravity: 9.81
t_end: 2.0
fluid:
  rho0: 1000.0
  viscosity: 0.0
  eos: {kind: tait, gamma: 7.0}
  sound_speed:
    factor: 10.0
    velocity_scale: 2.971
    velocity_scale_note: "sqrt(g H) with H = 0.9 m, the long-wave speed"
geometry:
  - {kind: tank, name: tank, origin: [0.0, 0.0], size: [2.0, 1.2], layers: 3}
  - {kind: fluid_block, name: water, origin: [0.0, 0.0], size: [2.0, 0.9]}
probes:
  output_dt: 0.01
  gauges:
    - {name: x0.25, x: 0.25}
    - {name: x0.50, x: 0.5}
    - {name: x1.00, x: 1.0}
    - {name: x1.50, x: 1.5}
    - {name: x1.75, x: 1.75}
  points:
    - {name: bottom, x: 1.0, y: 0.0}
    - {name: y0.10, x: 1.0, y: 0.1}
    - {name: y0.20, x: 1.0, y: 0.2}
    - {name: y0.30, x: 1.0, y: 0.3}
    - {name: y0.40, x: 1.0, y: 0.4}
    - {name: y0.50, x: 1.0, y: 0.5}
    - {name: y0.60, x: 1.0, y: 0.6}
    - {name: y0.70, x: 1.0, y: 0.7}
    - {name: y0.80, x: 1.0, y: 0.8}
  global_quantities: [kinetic_energy, potential_energy, mass]
  snapshot_times: [0.0, 1.0, 2.0]
numerics:
  dx: 0.025
  h_over_dx: 1.3
  kernel: cubic_spline
  integrator: symplectic
  cfl: 0.25
  alpha: 0.02
  delta_sph: {kind: fourtakas, coefficient: 0.1}
  boundary: adami
references:
  - name: pressure_profile
    requirement: >-
      The solver carries the hydrostatic pressure of the Tait fluid it solves, dp/dy = -rho(p) g with p = 0
      at the surface (0.5 % above rho0 g (H - y) at the bed), through the depth of still water (relative L2
      error over the probes at x = 1 m, averaged over the last half second). No order is asserted: at fixed
      h/dx the SPH gradient's lattice error (1 % for the cubic spline at h/dx = 1.3) does not vanish as dx
      falls (Quinlan, Basa & Lastiwka 2006), and the resting lattice rearranges over the run, at every h/dx
      tried (docs/still_water.md).
    reference: hydrostatic_pressure
    metric: relative_l2
    tolerance: 0.02
    tolerance_source: >-
      The two errors docs/still_water.md measures, neither of which vanishes as dx falls at fixed h/dx: the
      cubic spline's lattice gradient moment at h/dx = 1.3, M - 1 = 1.05 % (measurement 1: the settled
      pressure is the Tait column divided by M), plus the consistency error of the lattice once it has
      rearranged over the run, up to 1 % of either sign (measurement 2; Quinlan, Basa & Lastiwka 2006 for
      disordered particles): 1.05 % + 1 %, about 2 %. The control's smaller error (0.4 % at dx = 0.025 m) is
      the two partly cancelling, which no study bounds.
    probes: [y0.10, y0.20, y0.30, y0.40, y0.50, y0.60, y0.70, y0.80]
    time_window: [1.5, 2.0]
  - name: bottom_pressure
    requirement: >-
      The pressure on the bed equals the weight of the column, the Tait profile at the bed (the probe on
      the bed interpolates the fluid and the wall particles, which carry the wall condition's pressure; like the profile, it keeps
      the lattice gradient error of a fixed h/dx).
    reference: hydrostatic_bottom_pressure
    metric: relative_error
    tolerance: 0.05
    tolerance_source: >-
      Literature and a judgement: the same 2 % lattice error (Quinlan et al. 2006) plus the wall
      condition's extrapolated pressure, which the probe on the bed interpolates (Adami et al. 2012).
    bottom_probe: bottom
    time_window: [1.5, 2.0]
  - name: at_rest
    requirement: >-
      Water initialised in hydrostatic equilibrium stays at rest: kinetic energy / (m g H) below 1e-4 after
      the first 0.5 s.
    reference: kinetic_energy_rest
    metric: max_abs
    tolerance: 1.0e-4
    tolerance_source: >-
      A judgement on spurious currents: a uniform spurious speed of 1.4 % of sqrt(g H) gives
      KE / (m g H) = 1e-4, ten times the lattice noise expected of a settled WCSPH column.
    time_window: [0.5, 2.0]
  - name: flat_surface
    requirement: >-
      The free surface stays flat: the spread of the water level across the gauges stays below 1 % of H.
    reference: surface_flatness
    metric: max_abs
    tolerance: 0.01
    tolerance_source: >-
      Resolution: the gauges locate the free surface to about half a particle spacing, dx / 2 = 1.4 % of H
      at the coarsest dx of the ladder; 1 % of H is asked at the default dx (0.6 spacings).
    gauges: [x0.25, x0.50, x1.00, x1.50, x1.75]
    time_window: [0.5, 2.0]
  - name: contained
    requirement: No fluid particle passes through a wall.
    reference: wall_containment
    metric: fraction
    tolerance: 0.0
    tolerance_source: "Physics: a wall is impermeable, so no particle may cross it."
  - name: volume_kept
    requirement: >-
      The fluid keeps its volume: sum m / rho over the fluid particles stays within 1 % of the initial
      fluid area at every snapshot (mass is conserved by construction; the volume carries the
      compressibility error).
    reference: fluid_volume
    metric: max_abs
    tolerance: 0.01
    tolerance_source: >-
      Theory of weak compressibility: c0 = 10 v_max keeps |rho / rho0 - 1| near 1 % (Monaghan 1994), so
      the volume, sum m / rho, stays within about 1 %.
# Solution functionals (validation/functionals.py), verified along the ladder (validation/solution_verification.py).
functionals:
  - kind: bed_pressure
    name: bed_pressure
    description: Pressure on the bed at the tank's centre, averaged over the last half second (rho0 g H = 8829 Pa).
    probe: bottom
    window: [1.5, 2.0]
  - kind: bed_pressure
    name: pressure_mid_depth
    description: Pressure at y = 0.4 m, averaged over the last half second (rho0 g (H - y) = 4905 Pa).
    probe: y0.40
    window: [1.5, 2.0]
convergence:
  default: [0.05, 0.025, 0.0125]
  nightly: [0.05, 0.025, 0.0125, 0.00625]
