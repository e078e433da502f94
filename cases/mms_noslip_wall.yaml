# The method of manufactured solutions (Roache 2002; Salari & Knupp 2000) for the Adami no-slip wall, as
# Negi & Ramachandran (2022, Phys. Fluids 34, 117125, arXiv:2208.10848) apply it to SPH boundary conditions:
# a steady cellular flow in a channel periodic in x that meets the no-slip wall exactly (u = v = 0 and
# dp/dy = 0 at y = 0 and y = H), made an exact solution by the source terms the solver adds
# (reference_solver/sources.py). Code verification (docs/code_verification.md, section 10).
schema_version: 2
name: mms_noslip_wall
description: >-
  A unit channel periodic in x between no-slip Adami walls at y = 0 and y = 1 m, no gravity, nu = 0.01
  m^2/s, under the manufactured stream function psi = U sin(2 pi x) (1 - cos(2 pi y)) / (2 pi), U = 0.5 m/s,
  with the pressure P_b + P (pi psi / U)^2, P = 250 Pa above the walls' P_b = 2500 Pa, and its source
  terms. Started from the solution and run to 0.1 s; the particle velocity must follow it at an asserted
  order in dx, and the pressure within its numerical uncertainty.
dimension: 2
gravity: 0.0
t_end: 0.1
fluid:
  rho0: 1000.0
  viscosity: 0.01
  eos: {kind: tait, gamma: 7.0}
  sound_speed:
    factor: 10.0
    velocity_scale: 1.0
    velocity_scale_note: "2 U, the peak of |v| (k H / pi = 2)"
domain:
  box: [0.0, 1.0, 0.0, 1.0]
  periodic: [x]
manufactured: {solution: no_slip_channel, velocity: 0.5, pressure: 250.0, background: 2500.0}
geometry:
  - {kind: plate, name: lower, y: 0.0, x_range: [0.0, 1.0], side: below}
  - {kind: plate, name: upper, y: 1.0, x_range: [0.0, 1.0], side: above}
  - {kind: fluid_block, name: fluid, origin: [0.0, 0.0], size: [1.0, 1.0]}
probes:
  output_dt: 0.01
  global_quantities: [kinetic_energy, mass]
  snapshot_times: [0.0, 0.05, 0.1]
numerics:
  dx: 0.00625
  h_over_dx: 3.677  # 1.3 sqrt(8): h/dx = 1.3 at the coarsest rung, dx = 0.05 m
  kernel: wendland_c2
  integrator: symplectic
  cfl: 0.25
  alpha: 0.0
  delta_sph: {kind: none}
  boundary: adami
  wall_slip: no_slip
  kernel_correction: none
references:
  - name: velocity_field
    requirement: >-
      At t = 0.1 s the particle velocity follows the manufactured solution (relative L2 over the fluid
      particles, volume-weighted; the near-wall band is reported beside it).
    reference: manufactured_solution
    field: velocity
    time: 0.1
    solvers: [reference_sph]
    tolerance_source: gci_acceptance
    tolerance_reason: >-
      The exact field must lie within the velocity error's numerical uncertainty, the GCI band of the rung
      and its coarser ones (validation/evaluation/acceptance.py): an error that stops at a floor fails.
    convergence:
      expected_order: 1.0
      tolerance: 0.25
      tolerance_source: judgement
      tolerance_reason: >-
        The suite's stated agreement of orders, a quarter of the expected order (ORDER_SPREAD,
        validation/evaluation/convergence.py), the same for every case; not read off a run.
      # Source of the order, as for Poiseuille flow on the same ladder (h ~ dx^0.5, docs/code_verification.md,
      # sections 1 and 10): the lowest of the error terms present, the kernel smoothing error
      # h^2 = dx^(2 beta) = dx of the velocity's momentum balance, the particle-discretisation error falling
      # as a power of dx / h ~ dx^(1 - beta) (Quinlan, Basa & Lastiwka 2006) and the wall's own order, which
      # this case measures (Negi & Ramachandran 2022); no artificial viscosity (alpha = 0).
      solvers: [reference_sph]
  - name: pressure_field
    requirement: >-
      At t = 0.1 s the particle pressure above the background P_b follows the manufactured solution's
      (relative L2).
    reference: manufactured_solution
    field: pressure
    time: 0.1
    solvers: [reference_sph]
    tolerance_source: gci_acceptance
    tolerance_reason: >-
      As for the velocity: the exact pressure within the GCI band of the rung and its coarser ones.
    # No order is asserted for the pressure: its error is c0^2 times the density's, which the continuity
    # equation carries, and the kernel smoothing error of that equation vanishes for this divergence-free
    # velocity (the smoothing commutes with div), so none of the error terms of docs/code_verification.md,
    # section 1, fixes its order in advance. Its pairwise orders are reported (section 10).
convergence:
  default: [0.05, 0.025, 0.0125, 0.00625]
  nightly: [0.05, 0.025, 0.0125, 0.00625]
  # h ~ dx^0.5 (Quinlan, Basa & Lastiwka 2006): h/dx = 1.3, 1.84, 2.6, 3.68. At a fixed h/dx = 1.3 the
  # particle-discretisation error of the lattice the cellular flow deforms does not fall with dx
  # (docs/code_verification.md, section 10); with h ~ dx^0.5 it falls as a power of dx / h.
  h_rule: {growing: 0.5}
