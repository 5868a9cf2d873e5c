# Contact state of one robot, published by the simulator every step (optional in the
# simulator contract; the agent falls back on the scan when it is absent).

std_msgs/Header header           # stamp: sim time; frame_id: robot base frame (base_link)
bool in_contact                  # robot body touches an obstacle or wall at this step
uint32 contact_count             # steps in contact since the last reset
float32 clearance                # distance from the robot's outline to the nearest
                                 # obstacle, m (0 in contact; +inf if unknown or nothing near)
