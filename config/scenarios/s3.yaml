# S3 (docs/design.md §7): minimum-time docking, free arrival time and speed, S2's no-fly zones.
name: s3
description: >-
  Thesis 5.3: minimum-time docking with S2's no-fly zones, u_f free, tf free (IDVD with N = 70 nodes).
  Thesis result: IDVD arrival at 96.03 s, solved in 4.01 s (Table 5.8).
vehicle: flinders_auv
station: funnel_default
formulation: 7-state
current_m_s: {north: 0.25, east: 0.25}
start: {north_m: 50, east_m: 50, depth_m: 5, heading_deg: 10, surge_m_s: 0.3, heave_m_s: 0.0, yaw_rate_deg_s: 0.0}
dock: {north_m: 150, east_m: 75, depth_m: 10, heading_deg: 225}   # mouth faces 225 deg: arrive heading 45 deg
arrival: {surge_m_s: free, time_s: free}
objective: time
limits: {surge_thrust_n: 20, heave_thrust_n: 20, yaw_moment_nm: 20, yaw_rate_deg_s: 15,
         thrust_rate_n_s: 0.5, yaw_moment_rate_nm_s: 0.5}
no_fly_zones:
  - {north_m: 65, east_m: 55, depth_m: 6, radius_m: 1.5}
  - {north_m: 101, east_m: 62, depth_m: 7, radius_m: 2.0}
  - {north_m: 106, east_m: 70, depth_m: 7, radius_m: 2.5}
