schema: biped_drake.warm_start/1
note: 'Parameters of the step `biped-drake optimize` finds from the default guess on configs/paper.yaml
  (SSP/DSP1/DSP2 0.5/0.5/0.5 s, ZMP relaxed then enforced; exact gradients, row screening, scaled variables).
  A starting point only: `biped-drake optimize --warm-start` re-solves from it and the evaluator re-checks;
  it gives the same J. Layout: biped_drake/design/optimizer/shooting.py (Layout); written by biped_drake.design.optimizer.warm_start.save_warm_start.'
config: configs/paper.yaml
spring_mode: linear
free_rest_angles: true
J: 0.7972808358306107
durations_s:
- 0.5
- 0.5
- 0.5
parameters:
- -0.545176092319
- 3.228660841019
- -6.736889982278
- 4.447566532609
- -0.330333042888
- 0.677487069364
- -2.251798213019
- 1.856157587137
- -0.133645708897
- 0.35798722468
- -1.098558846431
- 0.770268694288
- -0.045600004268
- 0.166429686475
- -0.262276349611
- 0.087987701117
- 0.099678957665
- -0.42516281921
- 0.739562530475
- -0.435422846483
- 0.141305080429
- -0.594876927465
- 0.961013975736
- -0.535612011313
- -0.013783449148
- 0.61836715286
- 0.476918071379
- -0.303735015098
- 0.183474516225
- 0.081492075242
- 0.400259889579
- -3.243991810714
- 8.0
- -6.390475096027
- -0.163542563089
- 1.652819332213
- -4.304582100073
- 3.575775801351
- -0.05917289389
- 0.662741469141
- -1.826072622966
- 1.679651787281
- 0.078188488317
- 1.461100057706
- 0.02478858797
- 0.128224696929
- 0.585674870567
- -1.570796326795
