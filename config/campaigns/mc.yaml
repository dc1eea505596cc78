# Monte Carlo robustness campaigns (`auv-dock campaign`, auv_dock_sim.campaigns.sampling.CampaignConfig):
# thesis 4.8 (PS methods) and 5.5 (IDVD), docs/design.md §7 (MC1-MC3). Every trial draws its values
# uniformly, (4-57)/(4-58), from a numpy SeedSequence spawned per trial index of the campaign seed,
# plans the perturbed scenario with the nominal model and flies it in the 6-DoF SITL with the
# hydrodynamic coefficients scaled by U(1 - uncertainty, 1 + uncertainty) (simulator only); the online
# test flies the whole online loop instead (auv_dock_sim.core.online.run_online), judged against the
# true (perturbed) station, with the trial's seed for its USBL, navigation noise and hydrodynamics.
# SI units; degrees only in *_deg keys. Pose spreads are half-widths: value = nominal + U(-h, +h).
campaign:
  scenario: s1                # the nominal mission (thesis: the minimum-energy scenario, S1)
  trials: 200                 # trials per test (thesis: 200)
  uncertainty: 0.1            # +-10 % on every hydrodynamic coefficient of the simulator (thesis 4.8.1)
  mc1:                        # thesis 4.8.1 / 5.5: random initial pose
    description: start pose uniform +-(5 m, 5 m, 2 m, 20 deg)
    start: {north_m: 5.0, east_m: 5.0, depth_m: 2.0, heading_deg: 20.0}
  mc2:                        # thesis 4.8.2 / 5.5: random docking-station pose
    description: dock pose uniform +-(5 m, 5 m, 2 m, 20 deg)
    dock: {north_m: 5.0, east_m: 5.0, depth_m: 2.0, heading_deg: 20.0}
  mc3:                        # thesis 4.8.3 / 5.5: strong cross current, replaces the scenario's current
    description: cross current cx = 0, cy ~ U(0.2, 0.4) m/s
    current_m_s: {north: {low: 0.0, high: 0.0}, east: {low: 0.2, high: 0.4}}
  online:                     # online docking (docs/design.md §13): the whole loop, USBL to thrust, per trial
    description: S5 online, dock pose uniform +-(5 m, 5 m, 2 m, 20 deg), its own USBL, navigation and hydrodynamic draws
    scenario: s5              # the online scenario (its online.usbl is the sensor)
    dock: {north_m: 5.0, east_m: 5.0, depth_m: 2.0, heading_deg: 20.0}
