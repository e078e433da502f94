# Expected blind spots of `sphval sensitivity`: per case, the planted defects (reference_solver.faults) that
# no check of the case can catch, and why. A defect that a case misses and this file does not list is
# reported as "unexpectedly blind" and makes `sphval sensitivity` exit 1. Validated by
# validation.sensitivity.Expectations (unknown faults are refused).
hydrostatic_tank:
  viscosity_1e-3: >-
    Still water: the viscous term acts on velocity differences between neighbours, and a fluid at rest has
    none (Morris, Fox & Zhu 1997), so the hydrostatic state is the same with or without it.
  viscosity_1e-2: >-
    Still water: the viscous term acts on velocity differences between neighbours, and a fluid at rest has
    none (Morris, Fox & Zhu 1997), so the hydrostatic state is the same with or without it.
  alpha_x5: >-
    Still water: the artificial viscosity acts only on approaching pairs (v_ij . r_ij < 0; Monaghan 1992),
    which a fluid at rest does not have; larger alpha only damps the start-up transient faster.
  pressure_one_side: >-
    In the continuum limit the one-sided term (p_i + p_j) / rho_i^2 adds 2 p grad(rho) / rho^2 to the
    pressure force. In still water grad(rho) = rho g / c0^2, so the error is 2 p / (rho c0^2) of gravity:
    at most 2 g H / c0^2 = 2 % at the bed for c0 = 10 sqrt(g H), which moves the pressure profile by about
    1 %, below the 2 % the lattice gradient error already takes (Quinlan, Basa & Lastiwka 2006). Its
    defect, the lost momentum conservation, shows in moving water only.
  delta_sph_off: >-
    Density diffusion removes the high-frequency density noise of violent flows (Antuono, Colagrossi &
    Marrone 2012), and the Fourtakas et al. (2019) form vanishes on the hydrostatic state; water that
    starts at rest in hydrostatic equilibrium has little noise to remove within 2 s.
  gate_lag: The tank has no moving body, so a lag of the bodies' motion changes nothing.
  two_sided_bodies: The tank has no moving body, so the thin-body wall condition is never used.
dam_break:
  gate_lag: The dam break has no moving body, so a lag of the bodies' motion changes nothing.
  two_sided_bodies: The dam break has no moving body, so the thin-body wall condition is never used.
closed_gate:
  viscosity_1e-3: >-
    Still water on both sides of a closed gate: the viscous term acts on velocity differences between
    neighbours, and a fluid at rest has none (Morris, Fox & Zhu 1997).
  viscosity_1e-2: >-
    Still water on both sides of a closed gate: the viscous term acts on velocity differences between
    neighbours, and a fluid at rest has none (Morris, Fox & Zhu 1997).
  alpha_x5: >-
    Still water: the artificial viscosity acts only on approaching pairs (v_ij . r_ij < 0; Monaghan 1992),
    which a fluid at rest does not have.
  delta_sph_off: >-
    Water that starts at rest in hydrostatic equilibrium has little density noise for the diffusion to remove
    within 3 s, and the Fourtakas et al. (2019) form vanishes on the hydrostatic state.
  gate_lag: The closed gate does not move, so a lag of its motion changes nothing.
