/* Anchor of the vantage_ros_msgs library; its real content is idlc's ros_types.c. */
int vantage_ros_msgs_anchor(void) { return 0; }
