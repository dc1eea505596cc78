# One sample of a reference (planned) docking trajectory: state and feed-forward control.
# Frames: positions are in the NED frame {n} of the thesis (x north, y east, z down = depth);
# the enclosing message's header.frame_id is "map_ned" by convention. SI units throughout, names carry the unit;
# angles in radians.

float64 time_from_start_s      # time since ReferenceTrajectory.header.stamp

# Reduced 4-DoF state: position in {n}, heading and body-frame velocities
float64 north_m
float64 east_m
float64 depth_m
float64 heading_rad            # yaw psi, from north towards east
float64 surge_m_s              # body-frame forward velocity u
float64 heave_m_s              # body-frame downward velocity w
float64 yaw_rate_rad_s         # body-frame yaw rate r

# Feed-forward generalized forces in the body frame
float64 surge_thrust_n
float64 heave_thrust_n
float64 yaw_moment_nm
