# Outcome of one planner solve and which plan the vehicle is flying.
# Frames: positions are in the NED frame {n} of the thesis (x north, y east, z down = depth);
# header.frame_id is "map_ned" by convention. SI units throughout, names carry the unit;
# angles in radians.

std_msgs/Header header
uint32 plan_id                 # the solve this status reports on
string method                  # trajectory generator, e.g. "idvd", "lgl"
bool accepted                  # the new plan replaced the active one
string reason                  # why it was (not) accepted, human readable
float64 solve_time_s           # wall-clock solve time
uint32 iterations              # solver iterations
float64 cost                   # objective value of the solution
bool fallback_in_use           # the controller is flying a fallback plan
uint32 active_plan_id          # plan_id of the plan currently flown
string phase                   # "homing": a solve; "terminal": the final leg re-anchored on a new estimate
