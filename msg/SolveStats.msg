# Per-frame report of one capacitance-matrix solve.
Header header                           # stamp: of the ContactConstraints message answered
uint32 model_generation
uint32 constrained_vertices             # s: the constraints in force (on a coarse level, the nodes of that level)
int32 constraint_level                  # level of the constraints in force (thesis 3.4-3.6; see set_constraint_level)
float64 predicted_update_seconds        # cost model's prediction for the capacitance update at that level (3.6.2)
bool refactored                         # the constraint set changed: C^-1 was updated or refactored
float64 factor_seconds                  # updating (thesis 2.3) or refactoring the explicit 3s x 3s C^-1
float64 force_seconds                   # contact tractions, force and torque
float64 deformation_seconds             # full-surface summation in this callback (0: not done)
float64 capacitance_rcond               # reciprocal condition estimate of C
geometry_msgs/Wrench wrench             # same as the wrench topic
