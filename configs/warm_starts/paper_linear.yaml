schema: biped_drake.warm_start/1
note: 'Parameters of the step `biped-drake optimize` finds from the default guess on configs/paper.yaml
  (SSP/DSP1/DSP2 0.5/0.5/0.5 s, ZMP relaxed then enforced; exact gradients, row screening, scaled variables).
  A starting point only: `biped-drake optimize --warm-start` re-solves from it and the evaluator re-checks;
  it gives the same J. Layout: biped_drake/design/shooting.py (Layout); written by biped_drake.design.engine.save_warm_start.'
config: configs/paper.yaml
spring_mode: linear
free_rest_angles: true
J: 0.7964567665876603
durations_s:
- 0.5
- 0.5
- 0.5
parameters:
- -0.522662402488
- 3.108758061948
- -6.537029626343
- 4.337572444032
- -0.320262289953
- 0.601101239292
- -2.09322892925
- 1.763326206514
- -0.128365230121
- 0.313239207721
- -1.011982919666
- 0.723154229809
- -0.030073130451
- 0.067570695025
- -0.059624236256
- -0.043901063584
- 0.106552462049
- -0.452425692182
- 0.775666714725
- -0.437000801522
- 0.141214120845
- -0.600148644501
- 0.99118178611
- -0.554431736192
- -0.01355543419
- 0.615830298529
- 0.477625996121
- -0.307579796857
- 0.214127710067
- 0.136229728904
- 0.397119093906
- -3.24009204925
- 8.0
- -6.387648838299
- -0.199350362712
- 1.8188359565
- -4.595952778464
- 3.746636700389
- -0.095373297212
- 0.804976417626
- -2.04496394473
- 1.795123311272
- 0.076727713681
- 1.465801404927
- 0.024599020911
- 0.119880359487
- 0.585380734646
- -1.570796326795
