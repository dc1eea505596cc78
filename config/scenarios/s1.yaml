# S1 (docs/design.md §7): minimum-energy docking in a constant current, fixed arrival time and speed.
# Allowed ranges (README, Configuration): north/east |x| <= 1e5 m, depth 0-11000 m, headings |h| <= 360 deg,
# speeds and currents |v| <= 10 m/s, yaw rates <= 360 deg/s, times <= 1e6 s, thrusts <= 1e4 N, moments
# <= 1e5 N m, thrust/moment rates <= 1e4 N/s / 1e5 N m/s, zone radii <= 1e5 m. YAML 1.2 numbers (1e5).
name: s1
description: >-
  Thesis 4.6 / 5.2: minimum-energy docking in a current, tf = 120 s, u_f = 0.4 m/s. Thesis results:
  LPS/CPS/hp-AR J = 0.2060 (ES 54.61 %), hp-AR 2.84 s, LPS-50 125 s (Table 4.1); IDVD J = 0.262,
  ES 48.8 %, 6.7 s (Table 5.2).
vehicle: flinders_auv               # config/vehicles/<name>.yaml (or a path relative to this file)
station: funnel_default             # config/stations/<name>.yaml
formulation: 7-state                # or 10-state (thrusts as states)
current_m_s: {north: 0.25, east: 0.25}
start: {north_m: 50, east_m: 50, depth_m: 5, heading_deg: 10, surge_m_s: 0.3, heave_m_s: 0.0, yaw_rate_deg_s: 0.0}
dock: {north_m: 150, east_m: 75, depth_m: 10, heading_deg: 225}   # mouth faces 225 deg: arrive heading 45 deg
arrival: {surge_m_s: 0.4, time_s: 120}                              # either value may be the word free
objective: energy                   # energy | time | {energy: 1.0, time: 0.1}
limits: {surge_thrust_n: 20, heave_thrust_n: 20, yaw_moment_nm: 20, yaw_rate_deg_s: 15,
         thrust_rate_n_s: 0.5, yaw_moment_rate_nm_s: 0.5}            # rates used by the 10-state form
no_fly_zones: []
