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
dam_break:
  gate_lag: The dam break has no moving body, so a lag of the bodies' motion changes nothing.
poiseuille:
  gravity_plus5: >-
    The channel has no gravity (g = 0; the flow is driven by the case's body force, which the gravity faults
    do not scale), and 1.05 x 0 is 0.
  gravity_minus5: >-
    The channel has no gravity (g = 0; the flow is driven by the case's body force, which the gravity faults
    do not scale), and 0.95 x 0 is 0.
  alpha_x5: >-
    The case runs with alpha = 0 so that the profile measures the laminar viscous operator alone
    (Morris, Fox & Zhu 1997, eq. 8); 5 x 0 is 0.
  delta_sph_off: The case runs without density diffusion (delta_sph none), so switching it off changes nothing.
  gate_lag: The channel has no moving body, so a lag of the bodies' motion changes nothing.
