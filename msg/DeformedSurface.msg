# Deformed vertex positions; topology is in SurfaceTopology with the same model_generation.
Header header                           # stamp: of the ContactConstraints message answered
uint32 model_generation
geometry_msgs/Point[] positions         # [m] one per vertex, object frame
float64 deformation_seconds             # time of the full-surface GF summation
