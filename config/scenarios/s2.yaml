# S2 (docs/design.md §7): S1 plus three spherical no-fly zones (3-43).
name: s2
description: >-
  Thesis 4.6.3 / 5.2.2: S1 (minimum energy, tf = 120 s, u_f = 0.4 m/s) with three no-fly zones. Thesis
  results: hp-AR J = 0.2067, 8.94 s; LPS-80 516 s; IDVD J = 0.257, 4.5 s (Tables 4.3, 5.5, 6.1).
vehicle: flinders_auv
station: funnel_default
formulation: 7-state
current_m_s: {north: 0.25, east: 0.25}
start: {north_m: 50, east_m: 50, depth_m: 5, heading_deg: 10, surge_m_s: 0.3, heave_m_s: 0.0, yaw_rate_deg_s: 0.0}
dock: {north_m: 150, east_m: 75, depth_m: 10, heading_deg: 225}   # mouth faces 225 deg: arrive heading 45 deg
arrival: {surge_m_s: 0.4, time_s: 120}
objective: energy
limits: {surge_thrust_n: 20, heave_thrust_n: 20, yaw_moment_nm: 20, yaw_rate_deg_s: 15,
         thrust_rate_n_s: 0.5, yaw_moment_rate_nm_s: 0.5}
no_fly_zones:                       # centres (north, east, depth) and radii, m (thesis 4.6.3)
  - {north_m: 65, east_m: 55, depth_m: 6, radius_m: 1.5}
  - {north_m: 101, east_m: 62, depth_m: 7, radius_m: 2.0}
  - {north_m: 106, east_m: 70, depth_m: 7, radius_m: 2.5}
