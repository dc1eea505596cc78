# idvd_planner node (auv_dock_guidance.nodes.idvd_planner): the receding-horizon replanning of thesis
# 5.4 / Fig. 5.29. Read by the node's declared parameters and by
# auv_dock_guidance.core.replanner.ReplannerSettings (one source of truth).
idvd_planner:
  ros__parameters:
    scenario: s5_thesis             # config/scenarios/<name>.yaml (or a path): vehicle, bounds, zones, arrival
    method: idvd                    # trajectory generator (idvd online; lgl, cgl, lgr-hp for offline use)
    arrival_standoff_m: 2.0         # plans end this far short of the estimated station, on its axis (the
                                    #   controller flies the rest straight); 0: at the estimate
    replan_on_estimate: true        # the thesis's replanning flag on each new station estimate
    dock_change_threshold_m: 0.0    # an estimate raises the flag only if it moved more than this from the plan's (m) ...
    dock_change_sigmas: 0.0         #   and more than this many of its sigmas (Mahalanobis; 0: no such condition) ...
    sigma_shrink_ratio: 0.0         #   or if its largest sigma shrank to this fraction of the plan's estimate's (0: off)
    max_estimate_age_s: 0.0         # never plan on an estimate older than this (s; 0: any age)
    replan_period_s: 0.0            # also replan this long after the active plan started (0: off)
    deviation_threshold_m: 3.0      # also replan when the vehicle is this far from the plan (0: off)
    min_replan_interval_s: 2.0      # at most one attempt per this interval
    min_time_to_go_s: 15.0          # terminal phase this long before the arrival: no solves, new estimates
                                    #   re-anchor the final leg of the active plan instead
    terminal_range_m: 0.0           # ... and inside this range of the estimated station (m; 0: by time only)
    max_reanchor_m: 5.0             # a re-anchor that would shift the aim point further is refused (m)
    max_reanchor_rate_m_s: 0.1      # an estimate waits while the leg left would have to move faster to take it (m/s)
    nfz_clearance_m: 0.0            # plans keep this much more than each no-fly radius: room for tracking errors (m)
    reference_step_s: 0.5           # sample spacing of the published ReferenceTrajectory
    position_tolerance_m: 0.05      # acceptance: plan start/end position against X0 / Xf
    heading_tolerance_deg: 0.5      # acceptance: plan start/end heading against X0 / Xf
    bound_tolerance: 1.0e-3         # acceptance: allowed bound excess, fraction of the bound
    check_points: 1001              # acceptance: bounds and zones at this many uniform times over the plan
    arrival_delay_step_s: 5.0       # a rejected plan is tried again arriving this much later, ...
    max_arrival_delay_s: 20.0       #   up to this in all (0: never later; vehicle_sim stops 30 s after)
