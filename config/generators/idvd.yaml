# IDVD trajectory generator (thesis chapter 5); read by auv_dock_guidance.core.idvd.IdvdSettings.
idvd:
  basis: quintic-trig          # (5-25) with free jerk BCs; cubic-trig = (5-2), tau_f only
  nodes_fixed_time: 50         # N of (5-17) for fixed-time problems (thesis 5.2: N = 50)
  nodes_free_time: 70          # N for free-time problems (thesis 5.3: N = 70)
  quadrature_nodes: 24         # Gauss-Legendre nodes of the cost integral (4-9); 40 gave the same
                               # optimum (S1 J by Simpson equal to 7 digits), 10 % dearer Hessian
  bound_check_points: 8        # extra points between nodes where the bounds hold, moved to the peaks
  nfz_points_per_zone: 24      # no-fly-zone check points per sphere, spread where the path passes it
  nfz_window_margin_m: 3.0     # the zone checks cover the path within this distance of each sphere
                               # (24 over 3 m: S2 J 0.209736, S5 as with 40 over 5 m; 10 % cheaper
                               # Hessian, 15 % cheaper Jacobian)
  min_surge_m_s: 0.05          # keeps the heading (5-20) defined: u >= this at every node
  max_arrival_surge_m_s: 2.0   # upper bound of a free arrival surge
  constraint_handling: constraints   # constraints (hard, in the NLP) | penalty ((5-24))
  penalty_weight: 10000.0       # k of (5-24) when constraint_handling is penalty
  solver: sqp                  # sqp (sqpmethod + DAQP, exact convexified Hessian) | ipopt
  fallback_solver: ipopt       # tried from the same start when the solver fails; none = no fallback
  # sqp's Jacobian and Hessian compiled to C by the system compiler ($CC, else cc), once per
  # machine, cached in $AUV_DOCK_CACHE_DIR (else ~/.cache/auv_dock): the same numbers to the bit,
  # 2.5-3.5x faster to evaluate; false, or no compiler, = CasADi's virtual machine
  compile_functions: true
  compile_optimisation: 1      # the compiler's -O level for the SQP's functions: S5 compiles in
                               # ~18 s at 1 (~10 s at 0), its solves 1.2-1.4x faster than at 0
  compile_optimisation_ipopt: 0   # the same for IPOPT's (S5's Hessian: ~20 s at 0, minutes at 1)
  sqp_tolerance: 1.0e-6        # sqpmethod tol_pr and tol_du (S1, S2: J as with 1e-8 to 7 digits)
  sqp_max_iterations: 60       # sqpmethod max_iter (it converges in 5-15 when it converges)
  ipopt_tolerance: 1.0e-8      # IPOPT tol (1e-6 stops S2 5e-5 above the optimum)
  ipopt_max_iterations: 500    # IPOPT max_iter
  ipopt_max_wall_time_s: 2.0   # IPOPT max_wall_time: bounds a failing fallback in online replanning
  check_passes: 3              # re-solves after moving the check points to a dense check's findings
  smooth_abs_eps: 1.0e-8       # |a| ~ sqrt(a^2 + eps) inside the NLP (reported costs use |a|)
  # cold start of a fixed-time problem (measured: the optima of S1, S2, S5 and 8 seeds' online
  # plans have tau_f / tf = 0.19-0.24 and scaled end jerks tau_f^3 P''' / L of 59-68 along the
  # start-dock direction); 1.0 and 0.0 give nearly the thesis-style tau_f = tf, small jerks
  guess_tau_f_fraction: 0.22   # initial tau_f / tf
  guess_end_jerk: 61.0         # initial scaled jerk at both ends, along the horizontal start-dock line
  # a cold fixed-time SQP that fails from that guess starts once more from this one before the
  # fallback solver (none: straight to the fallback). Measured on 150 first plans (S5 with the
  # start and station perturbed): the SQP failed from 26 of them, 15 converged from here
  retry_guess_tau_f_fraction: 0.30
  retry_guess_end_jerk: 40.0
