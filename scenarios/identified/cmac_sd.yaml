# cosim tune scenarios/rig_tune_identified.yaml --variant cmac_sd: objective 1.84158 -> 0.0463646 in 42 evaluations
controller.zeta1: 0.027100918091133724
controller.zeta2: 0.026805537423740623
controller.lambda: 379.8642872219556
controller.beta_w: 0.2500185106950828
controller.beta_m: 0.24999999999998374
controller.beta_sigma: 0.2499999999999971
