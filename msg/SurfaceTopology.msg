# The simulated surface's connectivity and rest shape; latched, re-sent on every model load.
Header header
uint32 model_generation                 # increments with every successful load_model
string model_path
uint32 vertex_count
uint32[] triangles                      # 3 vertex ids per triangle, counter-clockwise seen from outside
geometry_msgs/Point[] rest_positions    # [m] in the object frame
uint32[] fixed_vertex_ids               # vertices held by the support (reference BVP)
