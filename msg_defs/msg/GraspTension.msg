# Decomposition of the contact forces into an external (resultant) force and internal
# forces by the virtual linkage (paper section IV, Williams and Khatib).
# For n contacts there are n*(n-1)/2 virtual links; link k joins fingers link_a[k] and
# link_b[k], e12[k] is the unit vector from finger a to finger b and sigma[k] is the
# tension along it (N, positive = squeezing).
std_msgs/Header header
string[] link_a
string[] link_b
float64[] sigma
geometry_msgs/Vector3[] e12
geometry_msgs/Vector3 external_force   # N, resultant of the contact forces on the object
string[] finger_names
geometry_msgs/Vector3[] internal_forces   # N, internal (squeezing) force per finger
