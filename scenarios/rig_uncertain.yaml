# The rig (issue 11), Table IV case: the four controllers driving the SRV02 motors in volts,
# joint angles read by quantised encoders, the uncertainty L(x, t) from t = 4 s.
#   reference -> controller -> voltage -> srv02 -> plant -> encoder -> controller
# Run: cosim run scenarios/rig_uncertain.yaml   (results in results/rig_uncertain/)
name: rig_uncertain
description: "Rig, Table IV case: SRV02 motors in volts, 4096-count encoders, uncertainty from t = 4 s"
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
  disturbance:
    component: disturbance        # L(x, t) = t_l + f_l as torques at the shafts from t_on = 4 s
    parameters: {t_on: 4.0}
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
  - plant.q1 -> disturbance.q1
  - plant.q2 -> disturbance.q2
  - disturbance.tau_d1 -> plant.tau_d1
  - disturbance.tau_d2 -> plant.tau_d2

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
  - disturbance.tau_d1
  - disturbance.tau_d2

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
# shaft torque (N.m). The control voltage is in the CSVs (voltage.v1, voltage.v2) and
# plotted by python -m cosim.analysis.rig_figures.
metrics:
  joints:
    A: {position: encoder.q1_m, reference: reference.q1_ref, torque: srv02.tau1}
    B: {position: encoder.q2_m, reference: reference.q2_ref, torque: srv02.tau2}
  path: {x: plant.x, y: plant.y, x_ref: reference.x_ref, y_ref: reference.y_ref}
