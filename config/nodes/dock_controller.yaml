# Traveling-waypoint guidance + sliding-mode controller (thesis 3.4, 4.6.2; docs/design.md §10).
# Read by auv_dock_guidance.core.control.ControllerSettings (the one source of truth for the gains);
# the dock_controller node takes the same file with --ros-args --params-file.
# Per axis: sigma = (v - v_ref) + lambda*e + kappa*integral(e),
#           T = T_ref(tau + lead) + D(v_ref) - D(v) - M*(lambda*(v - v_ref) + kappa*e + k*sat(sigma/phi)),
#           clipped to thrust_limit_fraction of the actuator limits.
dock_controller:
  ros__parameters:
    rate_hz: 20.0                   # control rate (thesis SITLSP); the node's timer and the SITL loop
    lookahead_m: 1.0                # traveling-waypoint sphere radius (thesis 3.4: 1 m, ~80 % of the hull)
    search_window_m: 5.0            # path searched ahead of the previous closest point per call (> lookahead)
    reference_step_s: 0.05          # uniform resampling step of the reference (dense polyline + state table)
    final_leg_extension_m: 10.0     # final leg extended along the dock axis so the waypoint runs past the end (4.6.2)
    actuator_lag_s: 0.2             # thruster time constant (s) to compensate: the reference thrust is fed forward
                                    #   actuator_lag_s + 0.5/rate_hz ahead (the hold delays by half a period); the
                                    #   node and the SITL replace it by the vehicle's sim thruster time constant
                                    #   (config/vehicles/flinders_auv.yaml: 0.3 s) when they know it
    los_weight: 1.0                 # nu: share of the LOS cross-track correction added to the reference heading (0..1)
    los_max_intercept_deg: 60.0     # the LOS correction is clamped to this: a distant path is approached at <= 60 deg
    terminal_los_weight: 0.0        # nu at the plan's end: arrive aligned with the reference heading (funnel axis) ...
    terminal_schedule_weight: 0.0   # share of the surge schedule correction at the plan's end: 0 = arrive at the
                                    #   planned surge (|du| <= 0.02 m/s) rather than on time (a late arrival is
                                    #   measured where the nose crosses the mouth, so lateness costs no position) ...
    terminal_blend_m: 4.0           # ... both blended in linearly over the last 4 m of the plan (0 = no terminal blend)
    # surge: e = schedule error along the path (m, > 0 ahead of the plan's timing), v = u
    surge_lambda_1_s: 0.3           # lambda: schedule error -> surge offset (1/s)
    surge_integral_1_s2: 0.05       # kappa: integral of the schedule error (1/s^2; 0 = off); removes steady biases
    surge_gain_m_s2: 0.3            # k: switching gain (m/s^2), bounds the unmodelled surge acceleration
    surge_boundary_layer_m_s: 0.05  # phi: boundary-layer width (m/s)
    surge_max_correction_m_s: 0.3   # clamp of lambda*e + kappa*integral (m/s)
    surge_damping_compensation: 1.0 # share of the equivalent control D(v_ref) - D(v) (0..1)
    # heave: e = depth error to the reference at the closest point (m), v = w
    heave_lambda_1_s: 0.5
    heave_integral_1_s2: 0.05       # e.g. the net buoyancy the reduced model lacks
    heave_gain_m_s2: 0.3
    heave_boundary_layer_m_s: 0.05
    heave_max_correction_m_s: 0.3
    heave_damping_compensation: 1.0
    # yaw: e = psi - (psi_ref + nu*LOS correction) (rad), v = r
    yaw_lambda_1_s: 1.0
    yaw_integral_1_s2: 0.05
    yaw_gain_deg_s2: 40.0           # k (deg/s^2)
    yaw_boundary_layer_deg_s: 3.0   # phi (deg/s)
    yaw_max_correction_deg_s: 10.0  # clamp of the heading correction rate (deg/s); plan limit is 15 deg/s
    yaw_damping_compensation: 0.0   # 0: the yaw damping is left to act (not cancelled): in the 6-DoF SITL the
                                    #   sway-yaw coupling (Munk moment) makes the reduced yaw damping wrong, and
                                    #   cancelling it let S3 spin up (bench/bench_controller.py, commit message)
    thrust_limit_fraction: 1.0      # commands clipped at this fraction of the actuator limits (saturation margin)
    integral_limit_fraction: 0.25   # anti-windup: the integral's share of the correction clamp
    safe_command: zero              # zero | station_keeping: held without a valid plan or with stale odometry
    odometry_timeout_s: 0.5         # the node holds the safe command when odometry is older than this (s)
