# S5 with the thesis's sensing (docs/design.md §7, §13): the thesis's online docking scenario (5.4,
# (5-34), (5-35)) as the thesis senses it: no online section, so the USBL is vehicle_sim's keys, a
# fix every t_update = 40 s with (5-35) noise, delivered at its ping (config/nodes/vehicle_sim.yaml);
# replans on each new estimate (Fig. 5.29). `dock` is the TRUE station; the planner only learns it
# from the fixes. Physics-limited: the last fix a plan can use comes ~42 m out (docs/design.md §13).
name: s5_thesis
description: >-
  Thesis 5.4 with its sensing (a fix every 40 s): online minimum-energy docking with a station at (180, 70, 11) m known only through
  USBL fixes with range-dependent noise (5-35), arrival at 120 s with a free arrival surge, six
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
