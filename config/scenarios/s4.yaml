# S4 (docs/design.md §7): S1 in the 10-state formulation (4-16): thrusts are states with bounded rates
# (4-17), so the boundary conditions fix them too (smooth departure and arrival, (4-7)/(4-8)).
name: s4
description: >-
  Thesis 4.7: S1 (minimum energy, tf = 120 s, u_f = 0.4 m/s) in the 10-state formulation with
  |dT/dt| <= 0.5 N/s (N m/s). Thesis results: J about 0.2107, hp-AR 39.7 s, LPS 1160 s (Table 4.5).
vehicle: flinders_auv
station: funnel_default
formulation: 10-state
current_m_s: {north: 0.25, east: 0.25}
start: {north_m: 50, east_m: 50, depth_m: 5, heading_deg: 10, surge_m_s: 0.3, heave_m_s: 0.0, yaw_rate_deg_s: 0.0}
dock: {north_m: 150, east_m: 75, depth_m: 10, heading_deg: 225}   # mouth faces 225 deg: arrive heading 45 deg
arrival: {surge_m_s: 0.4, time_s: 120}
objective: energy
limits: {surge_thrust_n: 20, heave_thrust_n: 20, yaw_moment_nm: 20, yaw_rate_deg_s: 15,
         thrust_rate_n_s: 0.5, yaw_moment_rate_nm_s: 0.5}
no_fly_zones: []
