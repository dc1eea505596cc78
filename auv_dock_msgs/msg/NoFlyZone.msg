# A spherical no-fly zone (obstacle) the planned trajectory must avoid.
# Frames: positions are in the NED frame {n} of the thesis (x north, y east, z down = depth);
# the enclosing message's header.frame_id is "map_ned" by convention. SI units throughout, names carry the unit;
# angles in radians.

float64 north_m                # centre in {n}
float64 east_m
float64 depth_m
float64 radius_m               # radius of the sphere
