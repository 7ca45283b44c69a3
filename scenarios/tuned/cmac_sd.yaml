# cosim tune scenarios/tuned.yaml --variant cmac_sd: objective 5.33285 -> 0.00594031 in 122 evaluations
controller.zeta1: 0.012230681743751436
controller.zeta2: 0.012439205091876295
controller.lambda: 1469.6006080751304
controller.beta_w: 0.25002133856648756
controller.beta_m: 0.2500000000000837
controller.beta_sigma: 0.2500000000000139
