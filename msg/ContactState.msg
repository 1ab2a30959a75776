# The contact between the object and the rigid tools after one unilateral-contact solve
# (thesis 5.3), with the local buffer model a remote device driver needs to render
# forces at its own rate (thesis 4.1): f_t(p) = f_t0 - sum_t' K_tt' (p_t' - p_t'0).
Header header                          # object frame; stamp of the tool poses solved for
uint32 model_generation
int32 constraint_level                 # level of the constraints in force (see set_constraint_level)
string[] tool_names                    # tools in the order used below
geometry_msgs/Point[] tool_origins     # p_t0 [m], object frame: the linearisation point
geometry_msgs/Wrench[] tool_wrenches   # on each tool, in its own frame, about its origin [N, N m]
uint32[] vertex_ids                    # active (displacement-constrained) vertices
uint32[] vertex_tool                   # index into tool_names per active vertex
geometry_msgs/Vector3[] vertex_forces  # [N] nodal force on the object at each active vertex, object frame
bool frictionless                      # true: only normal displacements are constrained
# Contact stiffness K_S = -a_S^T C^-1 (eq. 4.11), row-major 3 x stiffness_cols [N/m]:
# force on the object = K_S u, u = the active vertices' displacements stacked (x,y,z)
# (sticking: 3 per vertex) or their normal displacements (frictionless: 1 per vertex).
uint32 stiffness_cols
float64[] contact_stiffness
# Tool translation stiffness, row-major (3 T) x (3 T) [N/m]: block (t, t') is the
# force on the object through tool t per unit translation of tool t' (eq. 4.14-4.16).
float64[] tool_stiffness
uint32 passes                          # active-set passes used
bool converged                         # false: the pass budget ran out
