# The docking verdict at the end of an approach (docs/design.md §5): the docking-enabling
# conditions (3-52) at the arrival, the geometric capture of the nose by the funnel and the
# no-fly-zone clearance of the path; success ("docked") needs all of them.
# Frames: positions are in the NED frame {n} of the thesis (x north, y east, z down = depth);
# header.frame_id is "map_ned" by convention. SI units throughout, names carry the unit;
# angles in radians.

std_msgs/Header header         # stamp: the arrival (interpolated on the mouth plane), else the end

# Arrival: the vehicle's origin crossed the funnel's mouth plane within the arrival radius
bool arrived

# Errors of the vehicle with respect to the docking station's entry state X(tf), at the arrival
# (without one: where the approach ended)
float64 position_error_m       # Euclidean distance in {n}
float64 heading_error_rad      # wrapped to [-pi, pi], magnitude
float64 surge_error_m_s        # NaN when the arrival surge was free and unknown
float64 heave_error_m_s
float64 yaw_rate_error_rad_s

# Tolerances of (3-52)
float64 position_tolerance_m
float64 heading_tolerance_rad
float64 surge_tolerance_m_s
float64 heave_tolerance_m_s
float64 yaw_rate_tolerance_rad_s

# Per-condition results: |error| <= tolerance
bool position_ok
bool heading_ok
bool surge_ok
bool heave_ok
bool yaw_rate_ok

# Geometric capture where the nose crossed the mouth plane (NaN: it never crossed)
float64 capture_radial_m       # the nose's distance from the funnel axis
float64 approach_angle_rad     # larger of the body axis's and the nose course's angle to the axis
float64 mouth_radius_m         # R_d: capture_radial_m must not exceed it
float64 approach_tolerance_rad # alpha_d / 2: approach_angle_rad must not exceed it
bool captured                  # the nose crossed inside the mouth radius, within the angle

# Smallest clearance of the path from a no-fly sphere (m; < 0: entered; inf: no zones)
float64 nfz_min_clearance_m

bool success                   # docked: arrived, every condition, captured, clearance >= 0
string message                 # the verdict in one line (why not docked)
