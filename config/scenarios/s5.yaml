# S5 (docs/design.md §7, §13): the thesis's online docking scenario (5.4, (5-34)) with the sensing a
# vehicle has: a USBL fix every second, data-sheet range and bearing noise, acoustic latency,
# dropouts and multipath outliers (online.usbl). `dock` is the TRUE station; the guidance learns it
# only from the fixes. The thesis's own sensing (a fix every 40 s) is scenario s5_thesis.
name: s5
description: >-
  Thesis 5.4 with a realistic USBL: online minimum-energy docking with a station at (180, 70, 11) m
  known only through USBL fixes every 1 s (0.1 % range, 0.5 deg bearing noise), arrival at 120 s with a free arrival surge, six
  no-fly zones. Thesis results: 3 plans, J = 0.6, 12.5 s per solve (Table 5.10); SITL errors
  0.24 m, 0.74 deg (Table 5.11).
vehicle: flinders_auv
station: funnel_default
formulation: 7-state
current_m_s: {north: 0.25, east: 0.25}
start: {north_m: 50, east_m: 50, depth_m: 5, heading_deg: 10, surge_m_s: 0.3, heave_m_s: 0.0, yaw_rate_deg_s: 0.0}
dock: {north_m: 180, east_m: 70, depth_m: 11, heading_deg: 225}   # true station; arrive heading 45 deg
arrival: {surge_m_s: free, time_s: 120}
objective: energy
limits: {surge_thrust_n: 20, heave_thrust_n: 20, yaw_moment_nm: 15, yaw_rate_deg_s: 15,
         thrust_rate_n_s: 0.5, yaw_moment_rate_nm_s: 0.5}
no_fly_zones:                       # S2's three (thesis 4.6.3) and three more (docs/design.md §7)
  - {north_m: 65, east_m: 55, depth_m: 6, radius_m: 1.5}
  - {north_m: 101, east_m: 62, depth_m: 7, radius_m: 2.0}
  - {north_m: 106, east_m: 70, depth_m: 7, radius_m: 2.5}
  - {north_m: 125, east_m: 58, depth_m: 8, radius_m: 2.0}
  - {north_m: 145, east_m: 68, depth_m: 9, radius_m: 2.5}
  - {north_m: 160, east_m: 58, depth_m: 10, radius_m: 2.0}
online:                             # docs/design.md §13
  usbl: {period_s: 1.0,             # a ping every second
         range_sigma_fraction: 0.001, bearing_sigma_deg: 0.5,   # 1-sigma 0.1 % of range, 0.5 deg (data sheets)
         processing_delay_s: 0.2,   # + two-way travel time at 1500 m/s: fixes arrive 0.3-0.4 s after the ping
         dropout: 0.1, outlier_rate: 0.02, max_range_m: 500}
  estimator: {lock_fixes: 3}        # a consensus of the first three fixes before the filter locks
  planner:
    arrival_standoff_m: 0.5         # estimates within ~0.1 m: a short straight leg (2 m drifts in a cross current)
    nfz_clearance_m: 0.3            # plans keep 0.3 m more than each no-fly radius, room for tracking errors
    dock_change_sigmas: 1.0         # replan when the estimate moved > 1 sigma from the plan's ...
    sigma_shrink_ratio: 0.7         #   or its sigma shrank to 70 % of the plan's estimate's
    max_estimate_age_s: 3.0         # never on an estimate older than 3 s
    terminal_range_m: 20.0          # the last 20 m: re-anchor the final leg, no solves
  controller:
    terminal_los_weight: 0.3        # keep 30 % of the cross-track correction to the funnel axis at arrival
