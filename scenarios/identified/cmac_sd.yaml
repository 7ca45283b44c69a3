# cosim tune scenarios/rig_tune_identified.yaml --variant cmac_sd: objective 1.84164 -> 0.371339 in 33 evaluations
controller.zeta1: 0.07
controller.zeta2: 0.07
controller.lambda: 157.8085235423639
controller.beta_w: 2499.9999999999995
controller.beta_m: 0.2500000031409392
controller.beta_sigma: 0.2500000005807178
