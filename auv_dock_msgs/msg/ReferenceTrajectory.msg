# A planned docking trajectory, as produced by one planner solve.
# Frames: positions are in the NED frame {n} of the thesis (x north, y east, z down = depth);
# header.frame_id is "map_ned" by convention. SI units throughout, names carry the unit;
# angles in radians.
# header.stamp is the plan start time; ReferencePoint.time_from_start_s counts from it.

uint8 STATUS_OK=0              # solver converged, constraints satisfied
uint8 STATUS_INFEASIBLE=1      # problem reported infeasible
uint8 STATUS_SOLVER_FAILED=2   # solver stopped without a usable solution
uint8 STATUS_FALLBACK=3        # not a fresh solution: the fallback plan in use

std_msgs/Header header
uint32 plan_id                 # increases by one per solve
string method                  # trajectory generator, e.g. "idvd", "lgl"
string formulation             # "7-state" or "10-state"
float64 cost                   # objective value of the solution
uint8 status                   # one of STATUS_*
ReferencePoint[] points        # ordered by time_from_start_s
