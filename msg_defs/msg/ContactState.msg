# Contacts between the fingertips and the object, plus the object-ground contact.
std_msgs/Header header
Contact[] contacts
bool object_on_ground
float64 ground_force                   # N, normal force of the sphere-ground spring-damper
