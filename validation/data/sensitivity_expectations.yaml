# Expectations of `sphval sensitivity`, written before the runs they judge
# (validation.studies.sensitivity.expectations).
#
# Per case, the planted defects (reference_solver.faults) whose outcome is stated in advance:
#   expect: blind    no check of the case can catch it, and `reason` says why from the equations and the
#                    set-up (never from a run: a reason that says "measured" is refused);
#   expect: caught   stated for the record; the same as leaving the defect out.
# A defect not listed is expected to be caught. A defect that no check catches and that no `blind` entry
# excuses is "unexpectedly blind" and makes `sphval sensitivity` exit 1; a `blind` entry that is caught is
# reported as stale. A fault that cannot act on a case at all (a gate lag without a gate, the periodic seam
# without periodicity) is n/a from the fault's own declaration and needs no entry.
#
# An entry judges a row only when it was committed at or before the commit of the row's runs (git blame of
# its lines against the runs' recorded commit): change an entry in a commit whose message gives the reason,
# then rerun the rows it judges. An entry edited after its runs is reported as late and excuses nothing.
hydrostatic_tank:
  viscosity_1e-3:
    expect: blind
    reason: >-
      Still water: the viscous term acts on velocity differences between neighbours, and a fluid at rest
      has none (Morris, Fox & Zhu 1997), so the hydrostatic state is the same with or without it.
  viscosity_1e-2:
    expect: blind
    reason: >-
      Still water: the viscous term acts on velocity differences between neighbours, and a fluid at rest
      has none (Morris, Fox & Zhu 1997), so the hydrostatic state is the same with or without it.
  alpha_x5:
    expect: blind
    reason: >-
      Still water: the artificial viscosity acts only on approaching pairs (v_ij . r_ij < 0; Monaghan
      1992), which a fluid at rest does not have; a larger alpha only damps the start-up transient faster.
  delta_sph_off:
    expect: blind
    reason: >-
      Density diffusion removes the high-frequency density noise of violent flows (Antuono, Colagrossi &
      Marrone 2012), and the Fourtakas et al. (2019) form vanishes on the hydrostatic state; water that
      starts at rest in hydrostatic equilibrium has little noise to remove.
  dt_x1.5:
    expect: blind
    reason: >-
      Still water and a stable step: the symplectic scheme's time error is second order in dt
      (reference_solver/integrators.py), and with nothing moving there is no motion for it to be an error
      of; 1.5 x the step (Courant number 0.375 in h on the case's 0.25) is still inside the acoustic limit.
  eos_gamma_1:
    expect: blind
    reason: >-
      The start is the compressible hydrostatic state of whichever EOS the run has
      (eos.compressible_hydrostatic_density), and water at rest carries p = rho g depth whatever the
      exponent: gamma enters the pressure-density relation at second order in rho / rho0 - 1 <= g H / c0^2
      (1 % here), a change of 3 g H / c0^2 of 1 % of the pressure at the bed, far inside the profile's 1 %.
  kernel_w_x1.05:
    expect: blind
    reason: >-
      The scheme evaluates W only in Shepard-normalised ratios (the Adami wall state sum p W / sum W, the
      shift's W / W(dx)); density comes from the continuity equation, which uses dW/dr. A factor on W
      cancels in every ratio.
  half_kick_lost:
    expect: blind
    reason: >-
      At rest the rates vanish up to the start's lattice error, so a half kick of a vanishing rate changes
      nothing but the start-up transient, which it slows; the at-rest bound is on the kinetic energy, which
      the defect lowers.
  slip_swap:
    expect: blind
    reason: >-
      The wall's ghost velocity enters only the viscous terms (physical and artificial), which act on
      velocity differences, and still water has none.
dam_break:
  gravity_minus5:
    expect: blind
    reason: >-
      Gravity x 0.95 slows the collapse by sqrt(0.95): velocities -2.5 % and times +2.6 %, less than every
      reference's uncertainty here: Martin & Moyce's +-6 % in Z and +-0.05 in T, the shallow-water model's
      15 % (velocity) and 30 % (levels), Ritter's 15 % and 35 %. The one exact reference, energy
      conservation, is one-sided: a defect that takes energy away looks like dissipation. The hydrostatic
      tank's pressure_profile is there to catch it.
  kernel_gradient_x1.05:
    expect: blind
    reason: >-
      dW/dr x 1.05 enters both the continuity and the momentum equation. In nearly incompressible flow
      the pressure is whatever keeps div v near zero, so the pressure settles 1 / 1.05 lower and the motion
      is the same; the dam break's references are kinematic. The hydrostatic tank's pressure_profile is
      there to catch it.
  pressure_one_side:
    expect: blind
    reason: >-
      The one-sided term (p_i + p_j) / rho_i^2 differs from the symmetric one by 2 p grad(rho) / rho^2, a
      relative error of the pressure force of 2 p / (rho c0^2) <= 2 g H / c0^2 = 1.0 % for H = 2 m and
      c0 = 62.6 m/s, below every reference's uncertainty. The momentum it fails to conserve is not a
      conserved total here: the walls exchange momentum with the water.
  wall_pressure_no_gravity:
    expect: blind
    reason: >-
      The missing term is rho (g - a_w) . r_wf over at most the three wall layers: the wall pressure falls
      short by at most rho g 3 dx (740 Pa at dx = 0.025 m) in a layer one kernel support thick, so the
      water sinks into the wall by a fraction of a spacing, an error of O(dx / H) that vanishes with dx.
      Only an asserted convergence order could see it, and the matrix runs one dx.
  dt_x1.5:
    expect: blind
    reason: >-
      1.5 x the step (Courant number 0.375 in h on the case's 0.25) is still a stable step, and the
      symplectic scheme's second-order time error (reference_solver/integrators.py) grows by 2.25 from a
      level far below the checks' resolution. A step past the limit shows as a health stop, which fails
      every check.
  viscosity_1e-3:
    expect: blind
    reason: >-
      nu = 1e-3 m^2/s is a fifth of the viscosity the run already has: the artificial viscosity's
      effective nu = alpha h c0 / 8 = 0.02 x 0.0325 m x 62.6 m/s / 8 = 5.1e-3 m^2/s (Monaghan 1992, in
      2D). At Re = sqrt(g H) H / nu = 8900 the viscous layer on the bed grows to sqrt(nu t) = 5 cm by
      2.5 s, two spacings under a surge 0.3 to 1 m deep, and dissipates of order sqrt(nu t) / depth, a few
      per cent of the energy released, less than the references' uncertainty. Poiseuille and the standing
      wave's decay are there to catch it.
  eos_gamma_1:
    expect: blind
    reason: >-
      In weakly compressible flow at Ma ~ 0.1 the density varies by about Ma^2 = 1 %, and gamma enters the
      pressure-density relation at second order in it: the pressure moves by (gamma - 1) / 2 of 1 % of
      itself, and the kinematic references (front, depth, velocity) do not see the pressure.
  kernel_w_x1.05:
    expect: blind
    reason: >-
      The scheme evaluates W only in Shepard-normalised ratios (the Adami wall state sum p W / sum W); a
      factor on W cancels in every ratio.
  slip_swap:
    expect: blind
    reason: >-
      The ghost velocity enters only the viscous terms; the flow has no physical viscosity and its
      artificial viscosity acts on approaching pairs, so free slip on the bed changes the bed's shear only
      through alpha's share (nu_art = 5.1e-3 m^2/s), a boundary layer of two spacings under the surge.
  mass_x1.02:
    expect: blind
    reason: >-
      The masses scale the pressure force and the continuity rate by 1.02, which in nearly incompressible
      flow is a 2 % stiffer EOS: the pressure settles 2 % lower and the motion is the same; the case's
      references are kinematic (levels, fronts, times, velocities).
  hydrostatic_start_off:
    expect: blind
    reason: >-
      Started at rho0, the column compresses under its own weight by about g H / (2 c0^2) = 0.5 % in the
      first acoustic periods (H / c0 ~ 0.05 s) and then moves as the hydrostatic start does; the references
      are levels, fronts and times judged to 5 % and more.
  wall_mass_rho0:
    expect: blind
    reason: >-
      With the fixed wall mass rho0 V_w the bed row is pulled towards the wall by about
      (p / rho) (rho_w - rho0) / (rho_w h) (wall_states.adami_wall_state), a fraction of g in one row of
      particles under a surge many rows deep; the references are levels, fronts and velocities judged to
      15 % and more.
gate_transfer:
  pressure_one_side:
    expect: blind
    reason: >-
      A relative error of the pressure force of 2 p / (rho c0^2) <= 2 g H / c0^2 = 1.0 % for H = 1 m and
      c0 = 44.3 m/s, below every reference's uncertainty. The walls and the gate exchange momentum with the
      water, so there is no conserved total for the lost symmetry to show in.
  wall_pressure_no_gravity:
    expect: blind
    reason: >-
      The missing term is rho (g - a_w) . r_wf over at most the three wall layers: the wall pressure falls
      short by at most rho g 3 dx (590 Pa at dx = 0.02 m) in a layer one kernel support thick, an error of
      O(dx / H) that vanishes with dx. Only an asserted convergence order could see it, and the matrix
      runs one dx.
  dt_x1.5:
    expect: blind
    reason: >-
      1.5 x the step (Courant number 0.375 in h on the case's 0.25) is still a stable step, and the
      symplectic scheme's second-order time error grows by 2.25 from a level far below the checks'
      resolution.
  gravity_plus5:
    expect: blind
    reason: >-
      Gravity x 1.05 speeds the transfer by sqrt(1.05): times -2.4 %, velocities +2.5 %, kinetic energies
      +5 %, and leaves its end, the communicating-vessels level, where it was. Each shift is inside the
      uncertainty of what it would be compared with: the lumped and shallow-water models' quasi-steady
      Swamee (1992) discharge law, 25 to 30 %. Energy conservation is one-sided. The hydrostatic tank, the
      closed gate and the standing wave are there to catch it.
  gravity_minus5:
    expect: blind
    reason: >-
      Gravity x 0.95 slows the transfer by sqrt(0.95): times +2.6 %, velocities -2.5 %, kinetic energies
      -5 %, and leaves the communicating-vessels level where it was; each shift is inside the 25 to 30 %
      of the lumped and shallow-water models' discharge law. Energy conservation is one-sided: a defect
      that takes energy away looks like dissipation. The hydrostatic tank, the closed gate and the
      standing wave are there to catch it.
  eos_gamma_1:
    expect: blind
    reason: >-
      The exponent enters the pressure-density relation at second order in the density variation (about
      Ma^2 = 1 %), and the references are levels, times and energies judged to 5 to 30 %.
  kernel_w_x1.05:
    expect: blind
    reason: >-
      The scheme evaluates W only in Shepard-normalised ratios (the Adami wall and thin-body states); a
      factor on W cancels in every ratio.
  mass_x1.02:
    expect: blind
    reason: >-
      The masses scale the pressure force and the continuity rate by 1.02, which in nearly incompressible
      flow is a 2 % stiffer EOS: the pressure settles 2 % lower and the motion is the same; the case's
      references are kinematic (levels, fronts, times, velocities).
  hydrostatic_start_off:
    expect: blind
    reason: >-
      Started at rho0, the column compresses under its own weight by about g H / (2 c0^2) = 0.5 % in the
      first acoustic periods (H / c0 ~ 0.05 s) and then moves as the hydrostatic start does; the references
      are levels, fronts and times judged to 5 % and more.
  wall_mass_rho0:
    expect: blind
    reason: >-
      With the fixed wall mass rho0 V_w the bed row is pulled towards the wall by about
      (p / rho) (rho_w - rho0) / (rho_w h) (wall_states.adami_wall_state), a fraction of g in one row of
      particles under a surge many rows deep; the references are levels, fronts and velocities judged to
      15 % and more.
  slip_swap:
    expect: blind
    reason: >-
      The ghost velocity enters only the viscous terms; the flow has no physical viscosity and its
      artificial viscosity acts on approaching pairs, so the walls' and the gate's shear changes only
      through alpha's share, a boundary layer of two spacings.
poiseuille:
  c0_div3:
    expect: blind
    reason: >-
      Plane Poiseuille flow is parallel, u(y) along the plates: div v = 0, so the continuity equation
      leaves the density at rho0 and the pressure uniform, and the body force is balanced by the viscous
      stress alone (Morris, Fox & Zhu 1997, section 5.1); the sound speed enters through no term of the
      solution. Nor does it set the step: the viscous limit 0.125 h^2 / nu = 0.013 s is below the acoustic
      one, 0.25 h / c0 = 0.016 s at c0 and 0.049 s at c0 / 3 (Mach 0.3).
  pressure_one_side:
    expect: blind
    reason: >-
      The one-sided term differs from the symmetric one by p_j (1 / rho_i^2 - 1 / rho_j^2), which vanishes
      with the density's variation: the flow is parallel and div v = 0, so the pressure is uniform and its
      force zero in either form (Morris, Fox & Zhu 1997).
  wall_pressure_no_gravity:
    expect: blind
    reason: >-
      The term removed is (g + f - a_w) . sum rho r_wf W (Adami et al. 2012, eq. 27, with the body force
      f): g = 0, the plates do not move, and f is along the plates, where the along-plate parts of r_wf
      cancel over the periodic lattice; what could remain is at most rho |f| 3 dx = 0.024 Pa, 2e-3 of the
      pressure scale rho0 c0^2 = 10 Pa.
  eos_gamma_1:
    expect: blind
    reason: The density stays at rho0 in parallel flow (div v = 0), so the EOS is never away from p = 0.
  kernel_w_x1.05:
    expect: blind
    reason: >-
      The scheme evaluates W only in Shepard-normalised ratios (the Adami wall state); a factor on W
      cancels in every ratio.
  wall_mass_rho0:
    expect: blind
    reason: >-
      The wall mass rho0 V_w differs from rho_w V_w by the wall density's excess over rho0, and the wall
      pressure of a parallel flow at uniform pressure is zero: rho_w = rho0 and the two masses agree.
closed_gate:
  viscosity_1e-3:
    expect: blind
    reason: >-
      Still water on both sides of a closed gate: the viscous term acts on velocity differences between
      neighbours, and a fluid at rest has none (Morris, Fox & Zhu 1997).
  viscosity_1e-2:
    expect: blind
    reason: >-
      Still water on both sides of a closed gate: the viscous term acts on velocity differences between
      neighbours, and a fluid at rest has none (Morris, Fox & Zhu 1997).
  alpha_x5:
    expect: blind
    reason: >-
      Still water: the artificial viscosity acts only on approaching pairs (v_ij . r_ij < 0; Monaghan
      1992), which a fluid at rest does not have.
  gate_lag:
    expect: blind
    reason: The closed gate does not move, so a lag of its motion changes nothing.
  pressure_one_side:
    expect: blind
    reason: >-
      The one-sided term (p_i + p_j) / rho_i^2 adds 2 p grad(rho) / rho^2 to the pressure force; in still
      water grad(rho) = rho g / c0^2, so the error is 2 p / (rho c0^2) of gravity, at most 2 g H / c0^2 =
      2 % at the bed of tank A (H = 0.8 m, c0 = 28.0 m/s), the same on both faces of the gate: it moves a
      face's pressure by about 1 % of itself, inside the 2 % lattice error of the SPH pressure gradient
      that face_pressure's 5 % takes (Quinlan, Basa & Lastiwka 2006).
  wall_pressure_no_gravity:
    expect: blind
    reason: >-
      The missing term is rho (g - a_w) . r_wf. On the gate's vertical faces r_wf is horizontal but for
      the spread of the fluid beside a wall particle, whose vertical parts cancel away from the floor and
      the surface, so the gate's own wall state keeps its pressure; on the floor the wall pressure falls
      short by at most rho g 3 dx (590 Pa at dx = 0.02 m) in a layer one kernel support thick, an error
      of O(dx / H) that vanishes with dx. The hydrostatic tank, whose bed probe is at the floor, is there
      to catch it.
  dt_x1.5:
    expect: blind
    reason: >-
      Still water and a stable step: the symplectic scheme's time error is second order in dt, and with
      nothing moving there is no motion for it to be an error of.
  eos_gamma_1:
    expect: blind
    reason: >-
      Water at rest carries p = rho g depth whatever the exponent, and the start is the hydrostatic state
      of the run's own EOS; gamma enters at second order in g H / c0^2.
  kernel_w_x1.05:
    expect: blind
    reason: >-
      The scheme evaluates W only in Shepard-normalised ratios (the Adami wall and thin-body states); a
      factor on W cancels in every ratio.
  half_kick_lost:
    expect: blind
    reason: >-
      At rest the rates vanish up to the start's lattice error, so a half kick of a vanishing rate changes
      nothing but the start-up transient.
  slip_swap:
    expect: blind
    reason: >-
      The ghost velocity enters only the viscous terms, which act on velocity differences, and still water
      has none.
  mass_x1.02:
    expect: blind
    reason: >-
      The masses scale the pressure force and the continuity rate by 1.02: the pressure settles 2 % lower
      and face_pressure takes 5 %; the levels and the volume do not see a pressure.
standing_wave:
  pressure_one_side:
    expect: blind
    reason: >-
      The one-sided term adds 2 p grad(rho) / rho^2 to the pressure force, 2 g H / c0^2 = 2 % of gravity at
      the bed of this column (c0 = 10 sqrt(g H)), acting on the still part of the pressure; the wave's own
      pressure is 1 % of it.
  dt_x1.5:
    expect: blind
    reason: >-
      The symplectic scheme stays stable at 1.5 times the step (CFL 0.375) and its O(dt^2) error is far
      below the spatial error.
  eos_gamma_1:
    expect: blind
    reason: >-
      The wave's pressure is hydrostatic to first order and the exponent enters at second order in
      g H / c0^2 = 1 %: the frequency sqrt(g k tanh(k H)) does not contain the EOS.
  kernel_w_x1.05:
    expect: blind
    reason: >-
      The scheme evaluates W only in Shepard-normalised ratios (the Adami wall state); a factor on W
      cancels in every ratio.
  kernel_gradient_x1.05:
    expect: blind
    reason: >-
      dW/dr x 1.05 scales the pressure, viscous and artificial terms alike; the pressure settles lower and
      the wave's dissipation rises by about 5 %, inside the decay's 10 % tolerance; the frequency
      sqrt(g k tanh(k H)) does not contain the pressure's scale.
  delta_sph_off:
    expect: blind
    reason: >-
      A gentle wave at h/dx = 3 has little density noise for the diffusion to remove: the larger
      neighbourhood smooths the density itself.
  mass_x1.02:
    expect: blind
    reason: >-
      The masses scale the pressure force and the continuity rate by 1.02, a 2 % stiffer EOS: the pressure
      settles 2 % lower and the wave's motion, hydrostatic to first order, is the same.
elliptical_drop:
  viscosity_1e-3:
    expect: blind
    reason: >-
      The drop's Reynolds number A0 R^2 / nu is 1e5 at nu = 1e-3 m^2/s and its viscous time R^2 / nu is
      1000 s against a run of 4 ms.
  viscosity_1e-2:
    expect: blind
    reason: A0 R^2 / nu = 1e4 and R^2 / nu = 100 s against a run of 4 ms.
  c0_div3:
    expect: blind
    reason: >-
      c0 / 3 = 1867 m/s is still a sound WCSPH setting for this drop (Ma = 0.054; PySPH's example runs at
      1400 m/s): its O(Ma^2) error, nine times the case's, is 3e-3 of the motion, against a tolerance of
      1e-3 on the semi-axes that the case's c0 keeps compressibility far below (docs/code_verification.md,
      section 5.2); whether it shows is a matter of the constant of that Ma^2.
  kernel_gradient_x1.05:
    expect: blind
    reason: >-
      A factor on the pressure force is a factor on the EOS stiffness (c0 x 1.025); the drop's motion is
      fixed by incompressibility (Ma = 0.018), so only its pressure changes, not its shape.
  pressure_one_side:
    expect: blind
    reason: >-
      The one-sided term's error 2 p grad(rho) / rho^2 is of order Ma^2 = 0.03 % of the pressure force in
      this nearly uniform density, and the motion is fixed by incompressibility.
  dt_x1.5:
    expect: blind
    reason: >-
      The symplectic scheme stays stable at 1.5 times the step and its O(dt^2) error is far below the
      spatial error.
  eos_gamma_1:
    expect: blind
    reason: At Ma = 0.018 the density varies by 3e-4, and the exponent enters at second order in it.
  kernel_w_x1.05:
    expect: blind
    reason: >-
      The scheme evaluates W only in Shepard-normalised ratios (the Adami wall state); a factor on W
      cancels in every ratio.
  wall_mass_rho0:
    expect: blind
    reason: >-
      The plate's wall density exceeds rho0 by p / c0^2 = 5e6 Pa / (5600 m/s)^2 = 1.6e-4 of rho0, so the
      mass error pulls the bed row by about (p / rho) 1.6e-4 / h = 16 m/s^2, which moves it by 1e-4 m in
      4 ms: 1e-4 of the semi-axes, inside their 1e-3.
  free_slip_unmirrored:
    expect: blind
    reason: >-
      The ghost velocity enters only the viscous terms, and the drop runs inviscid (nu = 0, alpha = 0).
  slip_swap:
    expect: blind
    reason: >-
      The ghost velocity enters only the viscous terms, and the drop runs inviscid (nu = 0, alpha = 0).
  mass_x1.02:
    expect: blind
    reason: >-
      The masses scale the pressure force and the continuity rate by 1.02, a 2 % stiffer EOS at Ma = 0.018:
      the drop's motion is fixed by incompressibility, so only its pressure changes, not its shape.
taylor_green:
  kernel_gradient_x1.05:
    expect: blind
    reason: >-
      dW/dr x 1.05 scales the pressure and viscous forces and the continuity rate alike; in nearly
      incompressible flow the pressure settles 1 / 1.05 lower and the motion follows the viscous term,
      which the factor raises by 5 %: the decay rate moves by 5 % against an 18 % tolerance. The factor
      scales the error at every rung alike, so the observed orders stay in their band.
  dt_x1.5:
    expect: blind
    reason: >-
      The symplectic scheme stays stable at 1.5 times the step (Courant number 0.375) and its O(dt^2)
      error is far below the spatial one; the shift per unit time, D / dt = 4 h U, does not depend on dt.
  eos_gamma_1:
    expect: blind
    reason: At Ma = 0.1 the density varies by about 1 %, and the exponent enters at second order in it.
  kernel_w_x1.05:
    expect: blind
    reason: >-
      The scheme evaluates W only in Shepard-normalised ratios (the shift's W / W(dx)); a factor on W
      cancels in every ratio.
  mass_x1.02:
    expect: blind
    reason: >-
      The masses scale every pair sum (pressure, viscous, continuity) by 1.02: the viscous decay rate by
      2 %, against an 18 % tolerance, and the velocity field at t = 0.5 s by 2 % of 2 nu k^2 t = 0.32,
      0.6 %, against 7 %.
mms_noslip_wall:
  kernel_w_x1.05:
    expect: blind
    reason: >-
      Without delta-SPH or shifting the scheme evaluates W only in the Shepard-normalised ratios of the
      Adami wall state (Adami, Hu & Adams 2012); a factor on W cancels in every ratio.
mms_free_slip_wall:
  kernel_w_x1.05:
    expect: blind
    reason: >-
      Without delta-SPH or shifting the scheme evaluates W only in the Shepard-normalised ratios of the
      Adami wall state (Adami, Hu & Adams 2012); a factor on W cancels in every ratio.
