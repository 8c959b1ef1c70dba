# The tuner's members: the SPEC §7 square with the paper's disturbances over ±20 % mass,
# ±30 % inertia and a steady wind up to 5 N from any direction. `configs/tuning/smc.yaml`
# trains on members 0-7 (seeds 7000-7007); the validation flies members 100 on, which the
# tuner never sees. Circles and figure-eights are held out too (validation_curves.yaml).
scenario: ../scenarios/paper_integral.yaml
seed: 7000
draws:
  plant.mass_scale: {uniform: [0.8, 1.2]}
  plant.inertia_scale: {uniform: [0.7, 1.3]}
  disturbances.wind_n: {uniform: [0.0, 5.0]}
  disturbances.wind_dir_deg: {uniform: [0.0, 360.0]}
