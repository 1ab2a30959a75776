# Per-frame report of one capacitance-matrix solve.
Header header                           # stamp: of the ContactConstraints message answered
uint32 model_generation
uint32 constrained_vertices             # s
bool refactored                         # false when the constraint set was unchanged
float64 factor_seconds                  # forming and LU-factoring the 3s x 3s capacitance matrix
float64 force_seconds                   # contact tractions, force and torque
float64 deformation_seconds             # full-surface summation in this callback (0: not done)
float64 capacitance_rcond               # reciprocal condition estimate of C
geometry_msgs/Wrench wrench             # same as the wrench topic
