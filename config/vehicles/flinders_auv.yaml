# Flinders University AUV (Yazdani 2017, section 3.2 / Fig. 3.1: torpedo hull, about 1.2 m long, 0.2 m
# diameter; main propeller for surge, lateral tunnel thrusters for yaw, vertical tunnel thrusters for heave).
# The thesis does not publish the coefficients ("adopted from [135,136]"); this is the project's parameter
# set fixed in DESIGN.md section 9. Units are SI. Drag coefficients are negative.
name: flinders_auv
description: >-
  Flinders AUV (1.2 m x 0.2 m torpedo hull), reduced 4-DoF planning model (3-18)-(3-21) with effective
  inertias (rigid body + added mass); REMUS-100 (Prestero 2001) mass and added mass, surge drag
  calibrated to the thesis's S1 optimum J = 0.2060 (DESIGN.md section 9).
# A `sim:` section for the 6-DoF simulation model (3-1)-(3-17) may be added here; load_vehicle ignores it.
reduced_model:
  # m_u = m - X_udot = 30.5 + 0.93: m = 30.48 kg rounded to 30.5 kg and X_udot = -0.93 kg are the
  # REMUS-100 values of Prestero 2001, used as is (not scaled).
  mass_surge_kg: 31.43
  # m_w = m - Z_wdot = 30.5 + 35.5: Z_wdot = -35.5 kg is Prestero 2001's REMUS-100 value, used as is.
  mass_heave_kg: 66.0
  # I_r = I_z - N_rdot = 3.45 + 4.88: I_z = 3.45 kg m^2 and N_rdot = -4.88 kg m^2 are Prestero 2001's
  # REMUS-100 values, used as is.
  inertia_yaw_kg_m2: 8.33
  # X_u, linear surge drag: not a Prestero 2001 term; calibrated together with X_u|u| so that the optimal
  # solution of S1 reproduces the thesis's J = 0.2060 (ES 54.61 %); X_u / X_u|u| = 0.25 m/s (DESIGN.md 9).
  drag_surge_linear_kg_s: -4.539
  # X_u|u|, quadratic surge drag: calibrated with X_u for S1's J = 0.2060 (Prestero 2001's REMUS-100 value
  # is -1.62 kg/m, about 11 times smaller in magnitude). DESIGN.md 9.
  drag_surge_quadratic_kg_m: -18.157
  # Z_w, linear heave drag: not a Prestero 2001 term; project value for the 1.2 m x 0.2 m hull (DESIGN.md 9).
  drag_heave_linear_kg_s: -17.0
  # Z_w|w|, quadratic heave drag: Prestero 2001's REMUS-100 value (-131 kg/m; some derived models quote
  # -1310), used as is (DESIGN.md 9).
  drag_heave_quadratic_kg_m: -131.0
  # N_r, linear yaw drag: not a Prestero 2001 term; project value for the 1.2 m x 0.2 m hull (DESIGN.md 9).
  drag_yaw_linear_kg_m2_s: -4.0
  # N_r|r|, quadratic yaw drag: Prestero 2001's REMUS-100 value (-94 kg m^2), used as is (DESIGN.md 9).
  drag_yaw_quadratic_kg_m2: -94.0
