# Default parameters of deformable_sim (loaded by launch/deformable_sim.launch;
# launch args that are not empty override them).
model_path: ""              # GF model file; empty: the embedded default nodule
frame_id: deformable_object # object frame of wrench, surface and marker (REP 103)
shear_modulus: 10000.0      # G [Pa]; GFs are stored for G = 1 and scaled at run time
publish_rate: 30.0          # deformed-surface rate [Hz]; 0: after every solve
density: 0.0                # [kg/m^3]; > 0 turns on gravity as a body force (eq. 2.38)
gravity: [0.0, 0.0, -9.81]  # [m/s^2] in the object frame
