# A generalised trajectory retrieved by Gaussian Mixture Regression from a learned skill.
# means and variances are row-major, len(times) rows of len(dimension_names) columns:
# means[i * D + j] is dimension j at times[i]. variances hold the diagonal of the
# conditional covariance. Units: joint angles in rad, forces/tensions in N, positions in
# m, orientations as a unit quaternion (x, y, z, w).
std_msgs/Header header
string model_id
string mode                            # kinematic | tension | fingertip_forces
float64 smoothing                      # GMR smoothing factor epsilon
string[] dimension_names
string[] dimension_types               # joint | tension | force | position | orientation
float64[] times                        # s, relative to the start of the skill
float64[] means
float64[] variances
