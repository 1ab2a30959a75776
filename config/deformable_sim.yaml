# Default parameters of deformable_sim (loaded by launch/deformable_sim.launch;
# launch args that are not empty override them). Units: SI.
model_path: ""              # GF model file; empty: the embedded default nodule
zones: ""                   # zone file of a multizone object instead of model_path (docs/ros_api.md)
zone_update_rate: 2.0       # [Hz] how often the zones' frames are read from tf2 (0: until bonded)
frame_id: deformable_object # object frame of contacts, wrenches, surface and marker (REP 103)
shear_modulus: 10000.0      # G [Pa]; GFs are stored for G = 1 and scaled at run time
density: 0.0                # [kg/m^3]; > 0 turns on gravity as a body force (eq. 2.38)
gravity: [0.0, 0.0, -9.81]  # [m/s^2] in the object frame
indefinite_model: refuse    # refuse | symmetrize a model whose compliance is indefinite (docs/ros_api.md)
decompress_wavelet_models: false  # true: dense GFs for a compressed model (point tools, ~get_stiffness)

# rates
publish_rate: 30.0          # graphics loop: deformed surface [Hz]; 0: after every solve
contact_rate: 100.0         # contact solves for tf-driven tools / moved tools [Hz]
haptic_rate: 1000.0         # haptic loop [Hz]; 0: no haptic loop, ~<tool>/wrench per solve
solve_on_pose: false        # true: solve on every tool pose message, in order (deterministic replay)

# contact
contact_mode: frictionless  # frictionless | sticking (node-based, thesis 5.3)
max_passes: 30              # CMA solves (principal pivots) per contact frame
max_contact_vertices: 400   # budget; above it the constraint level is lowered (3.6.2)
max_update_seconds: 0.0          # [s] time budget of a capacitance update (3.6.2); 0: none
max_penetration: 0.0        # [m] deeper tools are refused (0: a quarter of the object size)
tf_timeout: 0.5             # [s] older tool transforms are stale
haptic_max_stiffness: 0.0   # [N/m] clamp of the rendered stiffness (eq. 4.35); 0: none

# safety of the rendered force (docs/ros_api.md, "Safety")
haptic_max_force: 3.0       # [N] |force| sent to a device never exceeds this
haptic_max_force_rate: 200.0  # [N/s] |change of force| per second
haptic_passivity: true      # passivity observer/controller in the haptic loop
haptic_max_extrapolation: 0.0  # [m] the buffer model is evaluated within this of its solve pose; 0: mean edge length
haptic_blend_time: 0.005    # [s] model switches (active set, constraint level, refusals) are blended over this
pose_timeout: 0.1           # [s] a tool without a new pose for this long is stale
stale_fade_time: 0.05       # [s] a stale tool's force fades to zero over this
broadcast_tool_frames: true # object frame -> tool frame on tf for pose-topic tools (RViz shows the wrenches)
blas_threads: 1             # BLAS/LAPACK threads for the process (OpenBLAS); 1 keeps the pool off the haptic path
region_of_interest: []      # vertex ids to deform (selective evaluation); empty: all

# get_stiffness (point probe, thesis 4.2)
probe_radius: 0.005         # [m] pressure-mask radius
rigid_stiffness: 5000.0     # [N/m] at support vertices and as the haptic clamp there

# tools: none by default (then ~contacts carries prescribed displacements). See
# config/tools_probe.yaml and config/tools_urdf.yaml.
tools: []
tool_description: ""        # URDF of the tools' links (for entries with urdf_link)
mesh_collision: auto        # URDF meshes: hull | decompose | auto
