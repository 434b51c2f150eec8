# One fingertip-object contact as rendered by the haptic god-object / proxy method.
# All vectors are in the header frame of the enclosing ContactState, SI units.
string finger                          # e.g. "thumb", "index"
bool in_contact                        # false: the proxy coincides with the fingertip
bool sliding                           # true: the friction force lies on the cone (slip)
geometry_msgs/Point point              # contact point on the object surface
geometry_msgs/Point proxy_position     # god-object (proxy) position
geometry_msgs/Vector3 normal           # unit surface normal, pointing out of the object
float64 normal_force                   # N, >= 0, magnitude along the normal
geometry_msgs/Vector3 friction_force   # N, tangential force on the fingertip
geometry_msgs/Vector3 force            # N, total force on the fingertip (normal + friction + damping)
