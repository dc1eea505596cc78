# One USBL fix of the docking station's transponder, measured by the AUV's transceiver.
# Frames: positions are in the NED frame {n} of the thesis (x north, y east, z down = depth);
# header.frame_id is "map_ned" by convention. SI units throughout, names carry the unit;
# angles in radians.
# Bearings are relative to the transceiver: azimuth about +z (down) from the vehicle's x axis,
# elevation positive below the horizontal plane, measured with the vehicle's attitude at the ping.
# header.stamp is the time of the ping (interrogation); the fix is delivered later, after the
# two-way acoustic travel time and the processing delay.

std_msgs/Header header

float64 slant_range_m          # slant range transceiver -> transponder
float64 azimuth_rad            # horizontal bearing
float64 elevation_rad          # depression angle
float64 sound_speed_m_s        # sound speed used to convert travel time to range
float64 range_noise_std_m      # 1-sigma range noise of this fix
float64 bearing_noise_std_rad  # 1-sigma noise of azimuth and elevation
