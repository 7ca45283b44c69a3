# cosim tune scenarios/tuned.yaml --variant pd: objective 5.35145 -> 0.0538062 in 11 evaluations
controller.Kp: 1050.0
controller.Kd: 0.5251042728302391
