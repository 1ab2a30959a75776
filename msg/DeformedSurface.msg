# Deformed vertex positions; topology is in SurfaceTopology with the same model_generation.
Header header                           # stamp: of the ContactConstraints message answered
uint32 model_generation
uint32[] vertex_ids                     # empty: positions of every vertex; else of these only (~region_of_interest)
geometry_msgs/Point[] positions         # [m] object frame, one per vertex (or per vertex_ids entry)
float64 deformation_seconds             # time of the full-surface GF summation
