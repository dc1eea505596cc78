# 6-DoF vehicle simulator (thesis 3.4 SITLSP; docs/design.md §4): publishes /clock, estimated and ground-truth
# odometry, USBL fixes every usbl_period_s and a DockingReport at arrival or timeout; takes WrenchStamped thrust.
# Read by auv_dock_sim.nodes.vehicle_sim (SimulatorSettings + VehicleSimNodeSettings). Navigation noise, RK4
# substeps and the arrival radius come from config/sim/sitl.yaml (shared with the SITL runner). SI units.
vehicle_sim:
  ros__parameters:
    scenario: s5_thesis             # scenario name or path: start, current, station, dock (the TRUE station)
    seed: 0                         # seed of the navigation noise, the uncertainty draw and (stream 1) the USBL noise
    uncertainty: 0.0                # hydrodynamic coefficients scaled by U(1 - x, 1 + x) (MC1: 0.1, thesis 4.8.1)
    step_rate_hz: 20.0              # integration step = clock advance per step (s = 1 / rate); the controller's rate
    usbl_period_s: 40.0             # t_update between USBL fixes (docs/design.md §13; ~3 plans over the run)
    usbl_first_fix_s: 0.0           # time of the first fix (the first step at or after it)
    usbl_noise_coefficient: 4.1e-6  # sigma(D_r) = c D_r^2, relative per-axis error of the perceived station (5-35); 0 = exact
    true_dock_from_scenario: true   # false: the true station is true_dock_* below (the scenario's dock stays the plan's)
    true_dock_north_m: 180.0
    true_dock_east_m: 70.0
    true_dock_depth_m: 11.0
    station_velocity_north_m_s: 0.0 # the true station moves at this velocity from its t = 0 position (m/s); 0, 0: the scenario's dock.velocity_m_s (at rest without one)
    station_velocity_east_m_s: 0.0
    mission_timeout_s: 0.0          # 0: the scenario's arrival time + sitl.yaml arrival_margin_s (300 s if free)
    navigation_noise: true          # false: exact navigation (the estimate is the truth)
    real_time_factor: 0.0           # 0: as fast as possible (lockstep with the controller); X > 0: X times real time
    odometry_rate_hz: 20.0          # odometry publishing rate (<= step_rate_hz; every n-th step)
    lockstep_timeout_s: 2.0         # as fast as possible: wall time to wait for the controller's command per step
    await_graph_s: 30.0             # wall time to wait before the first step for the estimator (USBL subscriber),
                                    #   odometry subscribers and a controller (thrust publisher); also how long a
                                    #   lockstep run pauses for a controller that went away (0: never wait)
    await_odometry_subscribers: 3   # odometry subscribers to wait for: estimator, planner, controller
