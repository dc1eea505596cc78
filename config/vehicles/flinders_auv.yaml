# Flinders University AUV (Yazdani 2017, section 3.2 / Fig. 3.1: torpedo hull, about 1.2 m long, 0.2 m
# diameter; main propeller for surge, lateral tunnel thrusters for yaw, vertical tunnel thrusters for heave).
# The thesis does not publish the coefficients ("adopted from [135,136]"); this is the project's parameter
# set fixed in docs/design.md §3. Units are SI. Drag coefficients are negative.
# Allowed ranges (README, Configuration): masses (0, 1e5] kg, inertias (0, 1e7] kg m^2, hydrodynamic
# coefficients |c| <= 1e7 (drags and added masses <= 0), gravity 9.7-9.9 m/s^2, places on the body
# |x| <= 100 m, thrusts (0, 1e4] N, thruster time constant (0, 10] s.
name: flinders_auv
description: >-
  Flinders AUV (1.2 m x 0.2 m torpedo hull), reduced 4-DoF planning model (3-18)-(3-21) with effective
  inertias (rigid body + added mass); REMUS-100 (Prestero 2001) mass and added mass, surge drag
  calibrated to the thesis's S1 optimum J = 0.2060 (docs/design.md §3).
# `actuators:` is what the guidance knows of the thrusters (load_vehicle: the controller's limits and
# lead). The `sim:` section at the end is the 6-DoF simulation model (3-1)-(3-17), read by
# load_sim_vehicle (load_vehicle ignores it), which checks that its thrusters imply `actuators:`.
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
  # solution of S1 reproduces the thesis's J = 0.2060 (ES 54.61 %); X_u / X_u|u| = 0.25 m/s (docs/design.md §3).
  drag_surge_linear_kg_s: -4.539
  # X_u|u|, quadratic surge drag: calibrated with X_u for S1's J = 0.2060 (Prestero 2001's REMUS-100 value
  # is -1.62 kg/m, about 11 times smaller in magnitude). docs/design.md §3.
  drag_surge_quadratic_kg_m: -18.157
  # Z_w, linear heave drag: not a Prestero 2001 term; project value for the 1.2 m x 0.2 m hull (docs/design.md §3).
  drag_heave_linear_kg_s: -17.0
  # Z_w|w|, quadratic heave drag: Prestero 2001's REMUS-100 value (-131 kg/m; some derived models quote
  # -1310), used as is (docs/design.md §3).
  drag_heave_quadratic_kg_m: -131.0
  # N_r, linear yaw drag: not a Prestero 2001 term; project value for the 1.2 m x 0.2 m hull (docs/design.md §3).
  drag_yaw_linear_kg_m2_s: -4.0
  # N_r|r|, quadratic yaw drag: Prestero 2001's REMUS-100 value (-94 kg m^2), used as is (docs/design.md §3).
  drag_yaw_quadratic_kg_m2: -94.0
# The generalised actuators (docs/design.md §4, §10): the [Tu, Tw, Tr] limits the controller saturates
# its commands at and the thrusters' time constant its feed-forward lead compensates (dock_controller's
# lead_from_vehicle, the SITL's controller_knows_thruster_lag). load_sim_vehicle checks that the sim:
# section's thrusters deliver exactly these.
actuators:
  # Tu: the main propeller's saturation (sim.thrusters.main_max_thrust_n), 2 x the planner's 20 N (thesis 4.6.5).
  max_surge_thrust_n: 40.0
  # Tw: both vertical thrusters at saturation (2 x sim.thrusters.vertical.max_thrust_n).
  max_heave_thrust_n: 40.0
  # Tr: the lateral pair at saturation on its 0.8 m lever (sim.thrusters.lateral: 0.8 m x 50 N).
  max_yaw_moment_nm: 40.0
  # First-order lag of every thruster (sim.thrusters.time_constant_s; docs/design.md §4).
  thruster_time_constant_s: 0.3
# 6-DoF simulation model (3-1)-(3-17), docs/design.md §3, §4: REMUS-100 structure and coefficients of
# Prestero 2001 ("Verification of a six-degree of freedom simulation model for the REMUS AUV", MIT/WHOI),
# used as is (not scaled to the 1.2 m hull). Body frame FRD, origin at the centre of gravity as (3-8)
# assumes. Surge, heave and yaw diagonal damping are NOT repeated here: load_sim_vehicle takes them from
# reduced_model above, and checks that m - X_udot, m - Z_wdot, I_z - N_rdot equal its inertias, so the
# planner's model is this model's reduction (roll, pitch, sway suppressed, off-diagonal terms dropped).
# The 6-DoF section (every value has its provenance on the line above):
sim:
  # Rigid body, gravity and buoyancy: M_RB (3-8) and g(eta) (3-15).
  rigid_body:
    # m: Prestero 2001's 30.48 kg, rounded as in reduced_model (docs/design.md §3).
    mass_kg: 30.5
    # I_xx: Prestero 2001.
    inertia_xx_kg_m2: 0.177
    # I_yy: Prestero 2001.
    inertia_yy_kg_m2: 3.45
    # I_zz: Prestero 2001.
    inertia_zz_kg_m2: 3.45
    # g; W = m g = 299.2 N (Prestero 2001: W = 299 N).
    gravity_m_s2: 9.81
    # B - W: neutral, as (3-15) assumes; REMUS-100 is ~ +7 N buoyant (Prestero 2001), the Flinders AUV
    # is taken as trimmed neutral (project decision).
    net_buoyancy_n: 0.0
    # BG = z_g - z_b: Prestero 2001 (z_g = 1.96 cm below the centre of buoyancy).
    metacentric_height_m: 0.0196
    # Nose ahead of the CG: half the 1.2 m hull (thesis 3.1.2); used by the capture check.
    nose_x_m: 0.6
  # Added mass M_A (3-9) with the sway-yaw / heave-pitch couplings, all Prestero 2001. C_A(V) is built
  # from this M_A (Fossen's skew-symmetric form), which yields Prestero's added-mass cross terms
  # (X_wq = -35.5, X_vr = 35.5, X_qq = X_rr = -1.93, Y_ura = X_udot, the Munk moments
  # M_uwa = -N_uva = -(Z_wdot - X_udot) = 34.57, ...): they are not repeated under lift.
  added_mass:
    # X_udot: Prestero 2001.
    x_udot_kg: -0.93
    # Y_vdot = Z_wdot (axisymmetric hull): Prestero 2001.
    y_vdot_kg: -35.5
    # Z_wdot: Prestero 2001.
    z_wdot_kg: -35.5
    # K_pdot: Prestero 2001.
    k_pdot_kg_m2: -0.0704
    # M_qdot = N_rdot: Prestero 2001.
    m_qdot_kg_m2: -4.88
    # N_rdot: Prestero 2001.
    n_rdot_kg_m2: -4.88
    # Y_rdot = N_vdot: Prestero 2001.
    y_rdot_kg_m: 1.93
    # Z_qdot = M_wdot = -Y_rdot (mirrored): Prestero 2001.
    z_qdot_kg_m: -1.93
    # M_wdot: Prestero 2001.
    m_wdot_kg_m: -1.93
    # N_vdot: Prestero 2001.
    n_vdot_kg_m: 1.93
  # Diagonal damping D(V) (3-14) of sway, roll and pitch (surge, heave, yaw: reduced_model above).
  damping:
    # Y_v = Z_w (axisymmetric hull, docs/design.md §3).
    sway_linear_kg_s: -17.0
    # Y_v|v| = Z_w|w| = -131: Prestero 2001.
    sway_quadratic_kg_m: -131.0
    # K_p: project value (fin damping; roll damping ratio ~0.5 with the metacentric stiffness W BG);
    # Prestero 2001 has only K_p|p|.
    roll_linear_kg_m2_s: -1.2
    # K_p|p|: Prestero 2001.
    roll_quadratic_kg_m2: -0.130
    # M_q = N_r (axisymmetric hull, docs/design.md §3).
    pitch_linear_kg_m2_s: -4.0
    # M_q|q| = N_r|r| = -94: Prestero 2001 (derived models also quote -188 or -9.4).
    pitch_quadratic_kg_m2: -94.0
  # Body + fin lift and cross-flow drag: Prestero 2001's combined coefficients minus their added-mass
  # parts (which C_A(V) supplies).
  lift:
    # Y_uv = Y_uvl + Y_uvf (body + fin lift): Prestero 2001's -28.6; it has no added-mass part.
    y_uv_kg_m: -28.6
    # Z_uw = Y_uv (mirrored): Prestero 2001.
    z_uw_kg_m: -28.6
    # M_uw: Prestero 2001's combined 24.0 minus the Munk moment 34.57 that C_A supplies.
    m_uw_kg: -10.57
    # N_uv: Prestero 2001's combined -24.0 minus the Munk moment -34.57 that C_A supplies.
    n_uv_kg: 10.57
    # Y_urf: Prestero 2001's Y_ur = 5.22 minus Y_ura = X_udot = -0.93.
    y_ur_kg: 6.15
    # Z_uqf: Prestero 2001's Z_uq = -5.22 minus Z_uqa = -X_udot = 0.93.
    z_uq_kg: -6.15
    # M_uqf: Prestero 2001's M_uq = -2.0 minus M_uqa = -Z_qdot = 1.93.
    m_uq_kg_m: -3.93
    # N_urf: Prestero 2001's N_ur = -2.0 minus N_ura = Y_rdot = 1.93.
    n_ur_kg_m: -3.93
    # Y_r|r| cross-flow drag: Prestero 2001.
    y_rr_kg_m: 0.632
    # Z_q|q| = -Y_r|r| (mirrored): Prestero 2001.
    z_qq_kg_m: -0.632
    # M_w|w| cross-flow drag: Prestero 2001.
    m_ww_kg: 3.18
    # N_v|v| = -M_w|w| (mirrored): Prestero 2001.
    n_vv_kg: -3.18
  # Flinders layout (thesis 3.1.2, Fig. 3.1; the thesis gives no dimensions: positions are project values).
  thrusters:
    # First-order lag of every thruster (docs/design.md §4: ~0.2-0.5 s; bench/bench_sitl.py --lag shows the
    # S1 arrival across that range).
    time_constant_s: 0.3
    # Main propeller (surge): 2 x the planner's 20 N (thesis 4.6.5).
    main_max_thrust_n: 40.0
    # Lateral tunnel pair: opposite thrusts for yaw; its sway force is allocated to zero.
    lateral:
      # Fore thruster on x_b (project value).
      fore_x_m: 0.4
      # Aft thruster on x_b (project value).
      aft_x_m: -0.4
      # Each; x the 0.8 m lever = 40 N m = 2 x the planner's 20 N m (thesis 4.6.5).
      max_thrust_n: 50.0
    # Vertical tunnel pair: equal thrusts for heave; its pitch moment comes from the pitch hold.
    vertical:
      # Fore thruster on x_b (project value).
      fore_x_m: 0.4
      # Aft thruster on x_b (project value).
      aft_x_m: -0.4
      # Each; both together 40 N = 2 x the planner's 20 N (thesis 4.6.5).
      max_thrust_n: 20.0
    # The vehicle's own pitch loop through the vertical pair, standing in for the stern planes that keep
    # pitch small (thesis 3.1.2); without it the hull is Munk-unstable in pitch near 0.5 m/s.
    pitch_hold:
      # k_theta (project value): keeps |theta| < 2 deg in S3's 0.93 m/s climbs (with 30 N m/rad the Munk
      # moment pitched the vehicle 11 deg and S3 missed the funnel); ~4.9 rad/s on I_y - M_qdot = 8.33 kg m^2.
      stiffness_nm_rad: 200.0
      # k_q (project value): damping ratio ~0.8 with M_q.
      damping_nm_s_rad: 60.0
