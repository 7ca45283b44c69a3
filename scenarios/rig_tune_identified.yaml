# rig_nominal.yaml's cmac_sd on the IDENTIFIED rig (issue 20): the plant and motor values
# of identified/rig.yaml (cosim fit scenarios/identify_rig.yaml), cmac_sd re-tuned on it.
#   cosim tune scenarios/rig_tune_identified.yaml --out results/rig_tune_identified
# Then check the gains (results/rig_tune_identified/cmac_sd.yaml; a copy in identified/) on
# the true rig: python -m cosim.analysis.identification check GAINS (docs/identification.md).
name: rig_tune_identified
description: "Rig, Table III case, identified plant: cmac_sd default and re-tuned gains"
start_time: 0.0
stop_time: 10.0
step_size: 0.001        # s, communication step = the rig's 1 kHz sample rate (= encoder.T_s)
algorithm: gauss_seidel
backend: auto

components:
  reference:
    component: reference          # circle: centre (0.0635, 0.20) m, radius 0.02 m, 5 s a lap
  plant:
    component: fivebar
    parameters:
      # THE one place the motors' rotor inertia enters: J1 = J2 = m L^2 / 12 + eta_g Kg^2 Jm
      #   = 8.736541666666668e-05 + 0.9 * 70^2 * 3.9e-7 = 8.7365e-05 + 1.7199e-03 kg.m2
      J1: 0.0018072654166666668
      J2: 0.0018072654166666668
      # The paper's motor viscosity L_m is replaced by the srv02 model (Beq + back-EMF
      # damping eta_g eta_m kt km Kg^2 / Rm = 0.015 + 0.069 N.m.s/rad), so it is 0 here.
      Lm1: 0.0
      Lm2: 0.0
    inputs: {tau_d1: 0.0, tau_d2: 0.0}   # no uncertainty
  controller:
    component: pd                 # replaced by each variant below
  voltage:
    component: voltage            # v = sat(tau / (eta_g Kg eta_m kt / Rm), 10 V)
  srv02:
    component: srv02              # SRV02 manual values, high gear; tau_c = 0.02 N.m
  encoder:
    component: encoder            # 4096 counts a turn, 50 Hz filtered derivative, T_s = 1 ms

initial:                # plant at rest on the reference's first point; encoders count from there
  - reference.q1_ref -> plant.q1_0
  - reference.q2_ref -> plant.q2_0
  - reference.q1_ref -> encoder.q1_0
  - reference.q2_ref -> encoder.q2_0

connections:
  - plant.q1 -> encoder.q1
  - plant.q2 -> encoder.q2
  - encoder.q1_m -> controller.q1
  - encoder.q2_m -> controller.q2
  - encoder.dq1_m -> controller.dq1
  - encoder.dq2_m -> controller.dq2
  - reference.q1_ref -> controller.q1_ref
  - reference.q2_ref -> controller.q2_ref
  - reference.dq1_ref -> controller.dq1_ref
  - reference.dq2_ref -> controller.dq2_ref
  - reference.ddq1_ref -> controller.ddq1_ref
  - reference.ddq2_ref -> controller.ddq2_ref
  - controller.tau1 -> voltage.tau1
  - controller.tau2 -> voltage.tau2
  - voltage.v1 -> srv02.v1
  - voltage.v2 -> srv02.v2
  - plant.dq1 -> srv02.dq1
  - plant.dq2 -> srv02.dq2
  - srv02.tau1 -> plant.tau1
  - srv02.tau2 -> plant.tau2

record:
  - reference.q1_ref
  - reference.q2_ref
  - reference.x_ref
  - reference.y_ref
  - plant.q1
  - plant.q2
  - plant.dq1
  - plant.dq2
  - plant.x
  - plant.y
  - encoder.q1_m
  - encoder.q2_m
  - encoder.dq1_m
  - encoder.dq2_m
  - controller.tau1
  - controller.tau2
  - voltage.v1
  - voltage.v2
  - srv02.tau1
  - srv02.tau2
  - srv02.i1
  - srv02.i2

parameter_files: [identified/rig.yaml]   # the identified J1 J2 Beq tau_c Rm m3, every variant

variants:
  cmac_sd:
    label: CMAC-SD on the identified rig
    components: {controller: {component: cmac_sd}}

tune:
  # tracking error (mrad^2) and torque chattering, as tuned.yaml
  objective: {mse_A: 1.0e6, mse_B: 1.0e6, chattering_A: 1.0e-3, chattering_B: 1.0e-3}
  cases:
    # through the exact angle: a quantiser's derivative is 0 and would cut the loop's gradient
    exact_encoder: {encoder.quantised: 0}
  evaluations: 40
  starts: 1
  seed: 1
  parameters:
    cmac_sd:
      # zeta >= 0.07, its design value: through the exact encoder the objective cannot see
      # count flips, which a stiffer robust term (Kp ~ 1/(2 zeta^2), Kd = Kp Y) turns into
      # torque chattering on the rig (components/cmac_sd/readme.md). Measured on the true
      # rig: left free (zeta -> 0.027) chattering x5.8; zeta >= 0.05 x2.2; >= 0.07 x1.14.
      controller.zeta1: {bounds: [0.07, 0.7], log: true}
      controller.zeta2: {bounds: [0.07, 0.7], log: true}
      controller.lambda: {relative: 10, log: true}
      controller.beta_w: {relative: 1.0e4, log: true}
      controller.beta_m: {relative: 1.0e4, log: true}
      controller.beta_sigma: {relative: 1.0e4, log: true}

metrics:
  # Tables III and IV: e = q_ref - q per joint (eq. 12), mean and mean square
  e_A: {mean: reference.q1_ref - encoder.q1_m, unit: mrad}
  mse_A: {mean_square: reference.q1_ref - encoder.q1_m, unit: mrad^2}
  e_B: {mean: reference.q2_ref - encoder.q2_m, unit: mrad}
  mse_B: {mean_square: reference.q2_ref - encoder.q2_m, unit: mrad^2}
  # more: mean and max |e|, rms torque, chattering (total variation per second), path
  mean_abs_e_A: {mean_abs: reference.q1_ref - encoder.q1_m, unit: mrad, label: mean |e_A|, group: more}
  max_abs_e_A: {max_abs: reference.q1_ref - encoder.q1_m, unit: mrad, label: max |e_A|, group: more}
  rms_tau_A: {rms: srv02.tau1, unit: N.m, label: rms tau_A, group: more}
  chattering_A: {total_variation_rate: srv02.tau1, unit: N.m/s, label: chattering tau_A, group: more}
  mean_abs_e_B: {mean_abs: reference.q2_ref - encoder.q2_m, unit: mrad, label: mean |e_B|, group: more}
  max_abs_e_B: {max_abs: reference.q2_ref - encoder.q2_m, unit: mrad, label: max |e_B|, group: more}
  rms_tau_B: {rms: srv02.tau2, unit: N.m, label: rms tau_B, group: more}
  chattering_B: {total_variation_rate: srv02.tau2, unit: N.m/s, label: chattering tau_B, group: more}
  rms_path_error: {rms: "hypot(plant.x - reference.x_ref, plant.y - reference.y_ref)", unit: mm, label: rms path error, group: more}
  max_path_error: {max: "hypot(plant.x - reference.x_ref, plant.y - reference.y_ref)", unit: mm, label: max path error, group: more}
  rms_v_A: {rms: voltage.v1, unit: V, label: rms v_A, group: voltage}
  max_abs_v_A: {max_abs: voltage.v1, unit: V, label: max |v_A|, group: voltage}
  chattering_v_A: {total_variation_rate: voltage.v1, unit: V/s, label: chattering v_A, group: voltage}
  rms_v_B: {rms: voltage.v2, unit: V, label: rms v_B, group: voltage}
  max_abs_v_B: {max_abs: voltage.v2, unit: V, label: max |v_B|, group: voltage}
  chattering_v_B: {total_variation_rate: voltage.v2, unit: V/s, label: chattering v_B, group: voltage}

figures:
  joints:
    title: joint positions against reference (Figs. 7, 11)
    panels:
      - {signals: [encoder.q1_m], reference: [reference.q1_ref], ylabel: "A: q1_m (rad)"}
      - {signals: [encoder.q2_m], reference: [reference.q2_ref], ylabel: "B: q2_m (rad)"}
  errors:
    title: tracking error (Figs. 8, 12)
    panels:
      - {signals: [reference.q1_ref - encoder.q1_m], ylabel: "A: e (rad)"}
      - {signals: [reference.q2_ref - encoder.q2_m], ylabel: "B: e (rad)"}
  torques:
    title: control torque at the shafts
    panels:
      - {signals: [srv02.tau1], ylabel: "A: tau (N.m)"}
      - {signals: [srv02.tau2], ylabel: "B: tau (N.m)"}
  voltages:
    title: control voltage (Figs. 9, 13)
    panels:
      - {signals: [voltage.v1], ylabel: "A: v (V)"}
      - {signals: [voltage.v2], ylabel: "B: v (V)"}
  path:
    title: end-effector path (Figs. 10, 14)
    xy: {x: plant.x, y: plant.y, x_ref: reference.x_ref, y_ref: reference.y_ref, scale: 1e3, xlabel: x (mm), ylabel: y (mm)}
