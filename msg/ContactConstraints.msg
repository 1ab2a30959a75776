# Prescribed displacements at surface vertices of the simulated object (thesis 2.2.3).
# Every listed vertex is switched from free (zero traction) to prescribed displacement;
# all other free vertices keep zero traction unless listed in traction_vertex_ids.
# An empty vertex_ids list releases all contact.
Header header                           # frame_id: the node's object frame, or empty; others are rejected
uint32[] vertex_ids                     # model vertex ids; each must be free and appear once
geometry_msgs/Vector3[] displacements   # [m] one per vertex_ids entry, in the object frame
uint32[] traction_vertex_ids            # optional: free vertices with an applied traction
geometry_msgs/Vector3[] tractions       # [Pa] one per traction_vertex_ids entry
