# Pseudospectral generators (thesis chapter 4); read by
# auv_dock_guidance.core.pseudospectral.PseudospectralSettings.
pseudospectral:
  lgl_nodes: 50                # N of the Legendre PS method (N + 1 LGL nodes, (4-25)); thesis 15-80
  cgl_nodes: 50                # N of the Chebyshev PS method (N + 1 CGL nodes, (4-33))
  guess: idvd                  # idvd (the thesis's practice) | straight (straight line)
  nfz_points_per_gap: 2        # lgl/cgl: no-fly checks between neighbouring nodes (interpolated)
  nfz_min_checks: 300          # lgr-hp: checks at the state points and between them, at least
                               # this many evenly spread over the plan (coarse intervals)
  nfz_tightening_passes: 2     # re-solves that inflate the spheres if the dense path cuts one
  min_arrival_surge_m_s: 0.05  # bounds of a free arrival surge
  max_arrival_surge_m_s: 2.0
  free_time_min_fraction: 0.3  # free tf within [0.3, 3] x the guess's tf
  free_time_max_fraction: 3.0
  tolerance: 1.0e-8            # IPOPT tol
  max_iterations: 1000         # IPOPT max_iter
  hessian: exact               # exact | limited-memory (IPOPT hessian_approximation)
  linear_solver: mumps         # the casadi wheels bundle MUMPS only
  mu_strategy: adaptive        # IPOPT barrier update; adaptive took 7 instead of 23 iterations (S1 hp)
  mu_oracle: quality-function  # its mu oracle for lgl/cgl (probing: S2 0.30 -> 0.46 s, loqo 0.88 s)
  mu_oracle_hp: probing        # ... for the hp meshes (vs quality-function: S1 -7 %, S2 -15 %,
                               # S4 -20 % IPOPT time, same meshes and J; medians of 2 on a 2-core VM)
  fast_steps_hp: true          # hp meshes: IPOPT's fast_step_computation and min_refinement_steps 0
                               # (no residual check, no forced refinement of the KKT solves): S1, S2,
                               # S4 the same iterations and J to 1e-13, IPOPT time -10/-11/-23 %; S3
                               # 272 -> 280 iterations, -11 % (A/B in one process). Not for lgl/cgl
                               # (S2: 10 -> 13 iterations)
  warm_duals_between_meshes: true   # hp: carry multipliers to the next mesh (warm IPOPT start)
  smooth_abs_eps: 1.0e-8       # |a| ~ sqrt(a^2 + eps) inside the NLP
  # hp-adaptive LGR (4.5): initial mesh hp-(2,4) as in thesis 4.6
  hp_initial_intervals: 2
  hp_initial_intervals_nfz: 20 # ... with no-fly zones (hp-(2,4) cannot steer around the spheres;
                               # 20: S2 4 meshes, 0.26 s, vs 10: 6 meshes, 0.45 s; S5 7 vs 9)
  hp_initial_degree: 4
  hp_min_degree: 4             # degree of new subintervals
  hp_max_degree: 12            # above this an interval is split instead of raised
  hp_tolerance: 1.0e-6         # eps_d of (4-46)/(4-47) (thesis 1e-6)
  hp_error_estimate: integrated  # integrated = (4-46) integrated over the interval: the state
                               # error (GPOPS-II form) | residual = (4-46) as written, which
                               # stalls on S4 (peaks at the non-collocated end; see mesh.py)
  hp_max_mesh_iterations: 10   # thesis 10
  hp_degree_increment: 1       # A of (4-50)
  hp_subdivision_factor: 2     # beta of (4-51)
  hp_max_curvature_ratio: 2.0  # r_max of (4-49)
  hp_max_subintervals: 4       # cap on n_k of (4-51) (8: S1/S2 one mesh fewer, S4 10-25 % slower)
  hp_keep_points_on_split: true  # a split interval gets at least the N_k+ of (4-50) in total
                               # (ceil(N_k+ / hp_min_degree) subintervals, Patterson, Hager & Rao
                               # 2015): a degree-12 interval is never cut into 2 x degree 4
  hp_min_time_energy_weight: 1.0e-3  # hp, minimum-time problems only: + this x energy index
                               # (4-9) in the NLP cost, so the controls tf does not fix (S3 heave)
                               # stop ringing at the grid scale. S3 after 10 meshes: 6264 points,
                               # error 5.9e-5 -> 625 points, 4.2e-6, tf unchanged (0 = off;
                               # 1e-4: 755 points, 1.1e-5; 1e-5: 916, 2.9e-5)
  dense_check_points: 2001      # plan samples for the dense no-fly and bound checks
  dense_bound_tolerance: 1.0e-4  # excess over a bound (fraction of it) that the message reports
  # post-optimality checks (relative deviations, see core/optimality.py)
  check_tolerance_global: 5.0e-2   # LGL / CGL (costates oscillate, thesis 4.6.1)
  check_tolerance_hp: 5.0e-3       # hp-LGR
