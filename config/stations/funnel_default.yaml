# Funnel-shaped docking station (Yazdani 2017, Fig. 3.2) and the docking-enabling conditions (3-52).
# The thesis names the symbols but gives no values for R_d, r_d, h_d, alpha_d, eps_u, eps_w; the values
# below are the project's choices fixed in docs/design.md §5. Allowed ranges (README, Configuration):
# lengths (0, 100] m, entrance angle (0, 360] deg, speed tolerances (0, 10] m/s, yaw rate (0, 360] deg/s.
name: funnel_default
description: Default funnel docking station (docs/design.md §5); tolerances per (3-52).
geometry:
  mouth_radius_m: 0.5        # R_d, funnel mouth radius (docs/design.md §5)
  throat_radius_m: 0.15      # r_d, funnel throat radius, must be < R_d (docs/design.md §5)
  sector_length_m: 1.0       # h_d, funnel sector length; also the arrival position tolerance of (3-52) (docs/design.md §5)
  entrance_angle_deg: 60     # alpha_d, entrance angle of the funnel (docs/design.md §5)
docking_enabling:
  heading_fraction_of_entrance_angle: 0.15   # |dpsi| <= 0.15 alpha_d = 9 deg, thesis (3-52)
  surge_m_s: 0.02            # eps_u (docs/design.md §5; the thesis says "in order of 1e-3 m/s" after (3-52))
  heave_m_s: 0.02            # eps_w (docs/design.md §5; same remark as eps_u)
  yaw_rate_deg_s: 6.0        # eps_r = 6 deg/s, thesis text after (3-52)
