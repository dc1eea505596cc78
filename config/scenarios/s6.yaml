# S6 (docs/design.md §17): the thesis's open case (6.3.4), a station towed behind a surface vessel.
# It moves north at 0.3 m/s from (90, 60, 11) m at t = 0, into a current that also sets a little
# across its track; its mouth faces aft (south), so the vehicle catches it from behind, heading
# north. `dock` is the TRUE station at t = 0; the guidance learns its position and velocity only
# from S5's realistic USBL fixes (a constant-velocity filter) and plans each intercept of the
# predicted station.
name: s6
description: >-
  A towed docking station: 0.3 m/s north from (90, 60, 11) m, into a current of 0.2 m/s against
  its track and 0.05 m/s across it, known only through USBL fixes every 1 s; a minimum-energy
  intercept at 240 s, closing on the station at 0.3 m/s.
vehicle: flinders_auv
station: funnel_default
formulation: 7-state
current_m_s: {north: -0.2, east: 0.05}   # against the tow, with a cross-set
start: {north_m: 50, east_m: 50, depth_m: 5, heading_deg: 10, surge_m_s: 0.3, heave_m_s: 0.0, yaw_rate_deg_s: 0.0}
dock: {north_m: 90, east_m: 60, depth_m: 11, heading_deg: 180,   # mouth aft: arrive heading north
       velocity_m_s: {north: 0.3, east: 0.0}}                    # towed: constant over ground
arrival: {surge_m_s: 0.3, time_s: 240}   # closing on the station at 0.3 m/s (0.8 m/s through the water)
objective: energy
limits: {surge_thrust_n: 20, heave_thrust_n: 20, yaw_moment_nm: 15, yaw_rate_deg_s: 15,
         thrust_rate_n_s: 0.5, yaw_moment_rate_nm_s: 0.5}
online:
  usbl: {period_s: 1.0, range_sigma_fraction: 0.001, bearing_sigma_deg: 0.5,
         processing_delay_s: 0.2, dropout: 0.1, outlier_rate: 0.02, max_range_m: 500}
  estimator: {lock_fixes: 3, motion_model: constant_velocity}   # a towed station: its velocity too
  planner:
    arrival_standoff_m: 0.5
    nfz_clearance_m: 0.3
    dock_change_sigmas: 1.0
    sigma_shrink_ratio: 0.7
    max_estimate_age_s: 3.0
    terminal_range_m: 20.0
  controller:
    terminal_los_weight: 0.3
