# cosim tune scenarios/rig_tune_identified.yaml --variant cmac_sd: objective 1.84164 -> 0.125177 in 23 evaluations
controller.zeta1: 0.05000000000000001
controller.zeta2: 0.05000000000000001
controller.lambda: 192.45603875849227
controller.beta_w: 2499.9999999999995
controller.beta_m: 0.2500000011214384
controller.beta_sigma: 0.2500000002073299
