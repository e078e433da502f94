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
standing_wave:
  alpha_x5: >-
    With free-slip walls the correct solver under-damps the wave by 43 % at dx = 0.025 (the viscous term's
    free-surface truncation; docs/code_verification.md, section 4.1). Five times alpha adds damping and
    brings the rate to -16 % of Lamb's: towards the reference, so the |error| metric cannot see it until the
    under-damping itself is removed.
  viscosity_1e-2: >-
    Twice the viscosity doubles the damping of a wave the correct solver under-damps by 43 %: the rate
    comes out +10 % of Lamb's, towards the reference, which the |error| metric cannot see (section 4.1).
  kernel_gradient_x1.05: >-
    A factor on the kernel gradient multiplies the pressure force, which in a weakly compressible fluid is a
    factor on the EOS stiffness (c0 x 1.025): the flow is the same with a pressure 5 % lower. The wave is
    nearly incompressible (Ma = 0.004): frequency moved by 0.1 %, decay from -43 % to -40 %.
  pressure_one_side: >-
    The one-sided term adds 2 p grad(rho) / rho^2 to the pressure force, 2 g H / c0^2 = 2 % of gravity at
    the bed of this column (c0 = 10 sqrt(g H)), acting on the still part of the pressure; the wave's own
    pressure is 1 % of it. Measured: frequency +0.08 % against +0.12 %, decay unchanged to 0.2 %.
  delta_sph_off: >-
    The Fourtakas et al. (2019) density diffusion vanishes on the hydrostatic state and its dissipation on a
    wave of k h = 0.3 is small: without it the frequency moves by 0.8 % and the decay by 0.1 %, inside their
    tolerances.
  dt_x1.5: >-
    The symplectic scheme stays stable at 1.5 times the step (CFL 0.375) and its O(dt^2) error is far below
    the spatial error: frequency and decay unchanged to 1e-5.
  gate_lag: The tank has no moving body, so a lag of the bodies' motion changes nothing.
elliptical_drop:
  gravity_plus5: The drop has no gravity (g = 0), so a factor on gravity changes nothing.
  gravity_minus5: The drop has no gravity (g = 0), so a factor on gravity changes nothing.
  alpha_x5: The drop runs with alpha = 0 (inviscid, as Monaghan's exact solution), so five times alpha is still 0.
  viscosity_1e-3: >-
    The drop's Reynolds number A0 R^2 / nu is 1e5 at nu = 1e-3 m^2/s and its viscous time R^2 / nu is 1000 s
    against a run of 4 ms: viscosity moves the semi-axes by 1e-5 (measured).
  viscosity_1e-2: >-
    A0 R^2 / nu = 1e4 and R^2 / nu = 100 s against a run of 4 ms: viscosity moves the semi-axes by 1e-5
    (measured).
  kernel_gradient_x1.05: >-
    A factor on the pressure force is a factor on the EOS stiffness (c0 x 1.025); the drop's motion is fixed
    by incompressibility (Ma = 0.07), so only its pressure changes, not its shape (semi-axes moved by 3e-5).
  pressure_one_side: >-
    The one-sided term's error 2 p grad(rho) / rho^2 is of order Ma^2 = 0.5 % of the pressure force in this
    nearly uniform density, and the motion is fixed by incompressibility: semi-axes moved by 1e-6.
  delta_sph_off: >-
    The drop starts from its exact pressure with no density noise to remove within 4 ms; without density
    diffusion the semi-axis error moves from 0.19 % to 0.21 %.
  wall_pressure_no_gravity: >-
    The term removed is (g - a_w) . sum rho r W, zero here: no gravity and a fixed plate.
  dt_x1.5: >-
    The symplectic scheme stays stable at 1.5 times the step and its O(dt^2) error is far below the spatial
    error (semi-axes moved by 1e-5).
  gate_lag: The drop has no moving body, so a lag of the bodies' motion changes nothing.
