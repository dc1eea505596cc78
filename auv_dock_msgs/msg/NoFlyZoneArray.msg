# The set of no-fly zones currently in force.
# Frames: positions are in the NED frame {n} of the thesis (x north, y east, z down = depth);
# header.frame_id is "map_ned" by convention. SI units throughout, names carry the unit;
# angles in radians.

std_msgs/Header header
NoFlyZone[] zones
