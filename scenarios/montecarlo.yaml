# Monte Carlo of Table IV: how robust is the ranking of the four controllers?
# Run: cosim sweep scenarios/montecarlo.yaml   (results in results/uncertain-sweep/)
#
# A sweep file: it names the scenario (the uncertain case, all four controllers, the
# uncertainty from t = 4 s) and draws 250 plants, the same 250 for every controller
# (common random numbers). Only the plant's parameters are drawn: the reference keeps
# the nominal link lengths for its inverse kinematics, so the controllers track a path
# computed for a robot that is not the one they drive (model mismatch, the point).
# Stated tolerances, uniform within +-x of the nominal (Table I, uniform rods):
#   link lengths L1..L5   +-1 %   (0.127 m: +-1.3 mm, machining and assembly)
#   link masses m1..m4    +-10 %  (0.065 kg: +-6.5 g, material and fasteners)
#   link inertias J1..J4  +-20 %  (mass and its distribution, both uncertain)
# The uncertainty L(x, t) is scaled by disturbance.gain, uniform in [0, 3]
# (0: none; 1: the paper's amplitudes a1..a4; 3: three times them).
# Per controller and over time: the median and 5-95 % band of |e_A| and |e_B|.
scenario: uncertain.yaml
sweep:
  samples: 250
  seed: 2024
  parameters:
    plant.L1: {relative: 0.01}
    plant.L2: {relative: 0.01}
    plant.L3: {relative: 0.01}
    plant.L4: {relative: 0.01}
    plant.L5: {relative: 0.01}
    plant.m1: {relative: 0.10}
    plant.m2: {relative: 0.10}
    plant.m3: {relative: 0.10}
    plant.m4: {relative: 0.10}
    plant.J1: {relative: 0.20}
    plant.J2: {relative: 0.20}
    plant.J3: {relative: 0.20}
    plant.J4: {relative: 0.20}
    disturbance.gain: {uniform: [0.0, 3.0]}
  bands:
    abs_e_A: abs(reference.q1_ref - plant.q1)     # rad
    abs_e_B: abs(reference.q2_ref - plant.q2)     # rad
