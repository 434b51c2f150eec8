# Pulling force per finger for the CyberGrasp exoskeleton (one actuator per finger).
# finger_names and forces have the same length; forces are in newtons, >= 0
# (the exoskeleton can only pull). The driver clamps them to the device limit.
std_msgs/Header header
string[] finger_names
float64[] forces
