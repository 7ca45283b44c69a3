# The rig (issue 11), Table III case: the four controllers driving the SRV02 motors in volts,
# joint angles read by quantised encoders, no uncertainty.
#   reference -> controller -> voltage -> srv02 -> plant -> encoder -> controller
# Run: cosim run scenarios/rig_nominal.yaml   (results in results/rig_nominal/)
name: rig_nominal
description: "Rig, Table III case: SRV02 motors in volts, 4096-count encoders, no uncertainty"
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

# record: left out, so every output of every unit is recorded: the controllers' own
# signals (cmac_sd's ds1, ds2; the others' s1, s2) included

variants:
  cmac_sd:
    label: CMAC with signed distance
    components: {controller: {component: cmac_sd}}
  cmac_smc:
    label: CMAC with SMC
    components: {controller: {component: cmac_smc}}
  rbf:
    label: RBF
    components: {controller: {component: rbf}}
  pd:
    label: PD
    components: {controller: {component: pd}}

# Errors from the measured angles (the rig sees only the encoders); "torque" is the srv02
# shaft torque (N.m). The control voltage (voltage.v1, voltage.v2) has its own rows in the
# table and figures/voltages.png (as the paper's Figs. 9 and 13).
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

# Requirements the paper implies (docs/requirements.md says where each bound comes from):
# the torque stays below the motor limit tau_max (the stability argument assumes no
# saturation, so reaching the limit fails), the error after the start transient stays
# below one count of the rig's 4096-count encoder (2 pi / 4096 rad = 1.534 mrad: what the
# paper's rig can resolve).
# On the rig the error is the measured one (encoder angles) and the amplifier's 10 V
# limit v_max is a limit too.
requirements:
  - id: torque_A
    text: joint A torque below the motor limit tau_max (never saturated)
    always: abs(controller.tau1) < controller.tau_max
  - id: torque_B
    text: joint B torque below the motor limit tau_max (never saturated)
    always: abs(controller.tau2) < controller.tau_max
  - id: voltage_A
    text: joint A voltage below the amplifier limit v_max (never saturated)
    always: abs(voltage.v1) < voltage.v_max
  - id: voltage_B
    text: joint B voltage below the amplifier limit v_max (never saturated)
    always: abs(voltage.v2) < voltage.v_max
  - id: track_A
    text: joint A error below one encoder count from 1 s to the end
    always: abs(reference.q1_ref - encoder.q1_m) < 1.534 mrad
    window: [1.0, 10.0]
  - id: track_B
    text: joint B error below one encoder count from 1 s to the end
    always: abs(reference.q2_ref - encoder.q2_m) < 1.534 mrad
    window: [1.0, 10.0]

figures:
  joints:
    title: joint positions against reference (Figs. 7, 11)
    panels:
      - {signals: [encoder.q1_m], reference: [reference.q1_ref], ylabel: "A: q1_m (rad)"}
      - {signals: [encoder.q2_m], reference: [reference.q2_ref], ylabel: "B: q2_m (rad)"}
  errors:
    title: tracking error (Figs. 8, 12), with zooms
    zoom: [[0, 0.5], [8, 10]]
    panels:
      - {signals: [reference.q1_ref - encoder.q1_m], unit: mrad, ylabel: "A: e (mrad)"}
      - {signals: [reference.q2_ref - encoder.q2_m], unit: mrad, ylabel: "B: e (mrad)"}
  errors_by_variant:
    title: tracking error, one column per controller (shared axes)
    layout: columns
    panels:
      - {signals: [reference.q1_ref - encoder.q1_m], unit: mrad, ylabel: "A: e (mrad)"}
      - {signals: [reference.q2_ref - encoder.q2_m], unit: mrad, ylabel: "B: e (mrad)"}
  path_error:
    title: path error |p - p_ref| against time
    panels:
      - {signals: ["hypot(plant.x - reference.x_ref, plant.y - reference.y_ref)"], unit: mm, ylabel: "path error (mm)"}
  torques:
    title: control torque at the shafts, one column per controller
    layout: columns
    panels:
      - {signals: [srv02.tau1], ylabel: "A: tau (N.m)"}
      - {signals: [srv02.tau2], ylabel: "B: tau (N.m)"}
  voltages:
    title: control voltage (Figs. 9, 13), one column per controller, limits +-v_max
    layout: columns
    panels:
      - {signals: [voltage.v1], limits: [voltage.v_max, -voltage.v_max], ylabel: "A: v (V)"}
      - {signals: [voltage.v2], limits: [voltage.v_max, -voltage.v_max], ylabel: "B: v (V)"}
  voltages_zoom:
    title: control voltage at the start and the steady end
    layout: rows
    zoom: [[0, 0.5], [8, 10]]
    panels:
      - {signals: [voltage.v1], ylabel: "A: v (V)"}
  path:
    title: end-effector path (Figs. 10, 14)
    xy: {x: plant.x, y: plant.y, x_ref: reference.x_ref, y_ref: reference.y_ref, unit: mm, xlabel: x (mm), ylabel: y (mm)}
