# Evaluation of the docking-enabling conditions (3-52) at the end of an approach:
# each error is compared with its tolerance; success is the conjunction of all conditions.
# Frames: positions are in the NED frame {n} of the thesis (x north, y east, z down = depth);
# header.frame_id is "map_ned" by convention. SI units throughout, names carry the unit;
# angles in radians.

std_msgs/Header header

# Errors of the vehicle with respect to the docking station's entry state
float64 position_error_m       # Euclidean distance in {n}
float64 heading_error_rad      # wrapped to [-pi, pi], magnitude
float64 surge_error_m_s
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
bool success                   # all conditions hold
