# Docking-station position estimator (thesis 5.4, (5-35); docs/design.md §11): USBL fixes + vehicle odometry
# -> geometry_msgs/PoseWithCovarianceStamped on /dock/pose_estimate (map, ENU).
# Read by auv_dock_guidance.nodes.dock_estimator (EstimatorSettings + DockEstimatorNodeSettings);
# take it with --ros-args --params-file config/nodes/dock_estimator.yaml. SI units; degrees only in *_deg keys.
dock_estimator:
  ros__parameters:
    scenario: s5_thesis             # scenario name or path: the station heading (the USBL gives position only)
    station_heading_from_scenario: true  # false: the published orientation is station_heading_deg instead
    station_heading_deg: 225.0      # direction the funnel mouth faces (NED, from north towards east)
    use_scenario_prior: false       # true: the scenario's dock is a prior (prior_sigma_m per axis); S5's dock is the TRUE station
    navigation_buffer_s: 5.0        # odometry kept to place each fix at its ping-time pose, interpolated (s; >= the
                                    #   fix latency: two-way travel time + processing; max_fix_age_s)
    sensor_qos: best_effort         # odometry and USBL subscriptions: best_effort (matches reliable and best-effort
                                    #   drivers, e.g. SensorDataQoS) | reliable (reliable publishers only)
    fix_queue_depth: 0              # USBL fixes queued while the node is busy; 0: all of them (KEEP_ALL, a burst is
                                    #   never dropped); N: the last N (DDS drops older ones without notice)
    noise_model: thesis             # covariance of a fix: thesis ((5-35), noise_coefficient) | range_bearing (data-sheet
                                    #   sigmas range_sigma_fraction and bearing_sigma_deg through the fix geometry)
    noise_coefficient: 4.1e-6       # sigma(D_r) = c D_r^2, relative per-axis DS position error (5-35) (1/m^2)
    range_sigma_fraction: 0.001     # range_bearing: 1-sigma slant-range error as a fraction of the range
    bearing_sigma_deg: 0.5          # range_bearing: 1-sigma of azimuth and of elevation (deg)
    min_sigma_m: 0.02               # floor of each axis's fix standard deviation (m)
    process_noise_m2_s: 0.0         # random-walk process noise of the station position (m^2/s per axis; 0 = static station)
    motion_model: static            # static (position + random walk) | constant_velocity (a towed station: position and
                                    #   horizontal velocity, p += v dt; core/estimation.py docstring)
    acceleration_noise_m2_s3: 1.0e-4  # constant_velocity: white-noise acceleration PSD per horizontal axis (m^2/s^3)
    velocity_prior_sigma_m_s: 1.0   # constant_velocity: 1-sigma per horizontal axis of the zero velocity a lock starts from (m/s)
    gate_probability: 0.999         # outlier gate: chi-square quantile (3 DoF) of the innovation's squared Mahalanobis distance
    max_fix_age_s: 5.0              # a fix older than this when processed is stale (s)
    max_navigation_lag_s: 1.0       # the navigation pose used must be this close to the fix's stamp (s)
    min_range_m: 0.5                # fixes with a slant range outside [min_range_m, max_range_m] are rejected (m)
    max_range_m: 2000.0
    prior_sigma_m: 0.0              # 1-sigma per axis of the prior (m), used only with use_scenario_prior
    # plausibility, applied to every fix (the first included); bearings outside [-pi, pi] / [-pi/2, pi/2] are rejected, never wrapped
    min_station_depth_m: 0.0        # a fix placing the station shallower than this is rejected (m; a negative depth is above the surface)
    max_station_depth_m: 100.0      # a fix placing the station deeper than this is rejected (m)
    max_range_noise_std_m: 100.0    # a fix reporting a larger 1-sigma range noise is rejected (m; S5's first fix, 133 m out: 12.7 m)
    max_bearing_noise_std_deg: 30.0 # a fix reporting a larger 1-sigma bearing noise is rejected (deg; S5's first fix: 1.6 deg)
    # lock and re-lock (beyond the thesis; core/estimation.py docstring)
    lock_fixes: 1                   # the filter initialises on this many mutually consistent plausible fixes (1: the first one, no delay)
    relock_after: 3                 # this many consecutive gate-rejected but mutually consistent fixes re-initialise the filter (0 = never)
