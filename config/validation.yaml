# The frozen validation campaign (docs/validation.md): `snakemake -j2 validation`.
# GENERATED ONCE by workflow/scripts/make_validation_cases.py (master seed 20261216); that script
# documents how the cases were drawn, this file is the frozen truth. Do not edit the cases, do not use
# them (or their seeds) in any test or tuning: the tuning set is tests/integration/test_blind.py.
# Validated against workflow/schemas/validation.schema.yaml.
master_seed: 20261216
analysis:
  config: config/config.yaml
  members: 5
  hypotheses:
    delay:
      bounds: [0.0, 0.1]
      grid: 5
      ensemble: 4
    modal_shape:
      bounds: [1.0, 5.0]
      grid: 5
      ensemble: 4
    modal_frequency:
      bounds: [0.75, 1.5]
      grid: 5
      ensemble: 4
    modal_damping:
      bounds: [0.0, 0.008]
      grid: 5
      ensemble: 4
    backlash:
      bounds: [0.0, 0.6]
      grid: 5
      ensemble: 4
    aeroelastic_wind:
      bounds: [0.0, 4.0]
      grid: 5
      ensemble: 4
nuisance: 1.0
sizes:
  aeroelastic_wind: {parameter: meso_rms, low: 0.7, high: 2.4, scale: value}
  delay: {parameter: extra_s, low: 0.02, high: 0.09, scale: value}
  modal_shape: {parameter: ins_slope_factor, low: 0.4, high: 2.5, scale: factor}
  modal_frequency: {parameter: factor, low: 0.1, high: 0.4, scale: factor}
  modal_damping: {parameter: zeta, low: 0.25, high: 1.0, scale: damping_loss}
  backlash: {parameter: width_deg, low: 0.03, high: 0.3, scale: value}
zeta_ref: 0.008
cases:
- id: l001
  kind: aeroelastic_wind
  plant: lumped
  seed: 522729849
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    aeroelastic_wind: {meso_rms: 1.6862}
- id: l002
  kind: aeroelastic_wind
  plant: lumped
  seed: 286096542
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    aeroelastic_wind: {meso_rms: 0.9061}
- id: l003
  kind: aeroelastic_wind
  plant: lumped
  seed: 465851280
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    aeroelastic_wind: {meso_rms: 1.4614}
- id: l004
  kind: aeroelastic_wind
  plant: lumped
  seed: 892593428
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    aeroelastic_wind: {meso_rms: 0.7991}
- id: l005
  kind: aeroelastic_wind
  plant: lumped
  seed: 1623299540
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    aeroelastic_wind: {meso_rms: 1.9743}
- id: l006
  kind: delay
  plant: lumped
  seed: 1125843844
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    delay: {extra_s: 0.0207}
- id: l007
  kind: delay
  plant: lumped
  seed: 1630333959
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    delay: {extra_s: 0.0295}
- id: l008
  kind: delay
  plant: lumped
  seed: 1425207962
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    delay: {extra_s: 0.0479}
- id: l009
  kind: delay
  plant: lumped
  seed: 1944405784
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    delay: {extra_s: 0.0498}
- id: l010
  kind: delay
  plant: lumped
  seed: 1757636827
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    delay: {extra_s: 0.0674}
- id: l011
  kind: modal_shape
  plant: lumped
  seed: 1081547100
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    modal_shape: {ins_slope_factor: 3.1309}
- id: l012
  kind: modal_shape
  plant: lumped
  seed: 2097603329
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    modal_shape: {ins_slope_factor: 2.1878}
- id: l013
  kind: modal_shape
  plant: lumped
  seed: 460819357
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    modal_shape: {ins_slope_factor: 1.7122}
- id: l014
  kind: modal_shape
  plant: lumped
  seed: 1255665609
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    modal_shape: {ins_slope_factor: 2.3123}
- id: l015
  kind: modal_shape
  plant: lumped
  seed: 1382481063
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    modal_shape: {ins_slope_factor: 1.5409}
- id: l016
  kind: modal_frequency
  plant: lumped
  seed: 844412746
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    modal_frequency: {factor: 1.198}
- id: l017
  kind: modal_frequency
  plant: lumped
  seed: 1560858915
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    modal_frequency: {factor: 1.1666}
- id: l018
  kind: modal_frequency
  plant: lumped
  seed: 1845847876
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    modal_frequency: {factor: 1.1029}
- id: l019
  kind: modal_frequency
  plant: lumped
  seed: 854398709
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    modal_frequency: {factor: 1.3987}
- id: l020
  kind: modal_frequency
  plant: lumped
  seed: 717598624
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    modal_frequency: {factor: 1.2559}
- id: l021
  kind: modal_damping
  plant: lumped
  seed: 2110376094
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    modal_damping: {zeta: 0.0007}
- id: l022
  kind: modal_damping
  plant: lumped
  seed: 279080140
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    modal_damping: {zeta: 0.00409}
- id: l023
  kind: modal_damping
  plant: lumped
  seed: 1923809678
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    modal_damping: {zeta: 0.00248}
- id: l024
  kind: modal_damping
  plant: lumped
  seed: 1680482834
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    modal_damping: {zeta: 0.00598}
- id: l025
  kind: modal_damping
  plant: lumped
  seed: 689243148
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    modal_damping: {zeta: 0.00497}
- id: l026
  kind: backlash
  plant: lumped
  seed: 2061680105
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    backlash: {width_deg: 0.0437}
- id: l027
  kind: backlash
  plant: lumped
  seed: 127631917
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    backlash: {width_deg: 0.0958}
- id: l028
  kind: backlash
  plant: lumped
  seed: 1305632224
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    backlash: {width_deg: 0.156}
- id: l029
  kind: backlash
  plant: lumped
  seed: 228652694
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    backlash: {width_deg: 0.1978}
- id: l030
  kind: backlash
  plant: lumped
  seed: 2003018018
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    backlash: {width_deg: 0.0681}
- id: l031
  kind: aeroelastic_wind+backlash
  plant: lumped
  seed: 547682200
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    aeroelastic_wind: {meso_rms: 1.9119}
    backlash: {width_deg: 0.146}
- id: l032
  kind: aeroelastic_wind+backlash
  plant: lumped
  seed: 584292066
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    aeroelastic_wind: {meso_rms: 1.6262}
    backlash: {width_deg: 0.2166}
- id: l033
  kind: aeroelastic_wind+backlash
  plant: lumped
  seed: 1638569666
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    aeroelastic_wind: {meso_rms: 1.431}
    backlash: {width_deg: 0.1423}
- id: l034
  kind: aeroelastic_wind+modal_frequency
  plant: lumped
  seed: 1585106572
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    aeroelastic_wind: {meso_rms: 1.3907}
    modal_frequency: {factor: 1.234}
- id: l035
  kind: aeroelastic_wind+modal_frequency
  plant: lumped
  seed: 763684440
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    aeroelastic_wind: {meso_rms: 2.1615}
    modal_frequency: {factor: 1.2416}
- id: l036
  kind: aeroelastic_wind+modal_frequency
  plant: lumped
  seed: 903251588
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    aeroelastic_wind: {meso_rms: 2.0664}
    modal_frequency: {factor: 1.2677}
- id: l037
  kind: delay+backlash
  plant: lumped
  seed: 1050268754
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    delay: {extra_s: 0.0486}
    backlash: {width_deg: 0.2792}
- id: l038
  kind: delay+backlash
  plant: lumped
  seed: 376213591
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    delay: {extra_s: 0.0852}
    backlash: {width_deg: 0.1538}
- id: l039
  kind: delay+backlash
  plant: lumped
  seed: 519254862
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    delay: {extra_s: 0.071}
    backlash: {width_deg: 0.2986}
- id: l040
  kind: aeroelastic_wind+delay
  plant: lumped
  seed: 2038318644
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    aeroelastic_wind: {meso_rms: 2.3669}
    delay: {extra_s: 0.076}
- id: l041
  kind: aeroelastic_wind+delay
  plant: lumped
  seed: 1707752135
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    aeroelastic_wind: {meso_rms: 1.6922}
    delay: {extra_s: 0.0745}
- id: l042
  kind: aeroelastic_wind+delay
  plant: lumped
  seed: 99393644
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    aeroelastic_wind: {meso_rms: 2.0161}
    delay: {extra_s: 0.0445}
- id: l043
  kind: none
  plant: lumped
  seed: 191397566
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects: {}
- id: l044
  kind: none
  plant: lumped
  seed: 755881995
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects: {}
- id: l045
  kind: none
  plant: lumped
  seed: 492021241
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects: {}
- id: l046
  kind: none
  plant: lumped
  seed: 1054468063
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects: {}
- id: l047
  kind: none
  plant: lumped
  seed: 316715584
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects: {}
- id: l048
  kind: none
  plant: lumped
  seed: 963127431
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects: {}
- id: l049
  kind: none
  plant: lumped
  seed: 1181098132
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects: {}
- id: l050
  kind: none
  plant: lumped
  seed: 225143771
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects: {}
- id: d001
  kind: aeroelastic_wind
  plant: distributed
  seed: 1449694417
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    aeroelastic_wind: {meso_rms: 0.8935}
- id: d002
  kind: aeroelastic_wind
  plant: distributed
  seed: 1476316820
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    aeroelastic_wind: {meso_rms: 1.9053}
  model_errors: {excitation_scale: 1.1408, meso_slope: -3.1613, cnaphi_scale: 0.9213, estimator_gain: 1.005, frequency_drift: 1.0296}
- id: d003
  kind: aeroelastic_wind
  plant: distributed
  seed: 1264909018
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    aeroelastic_wind: {meso_rms: 0.9236}
- id: d004
  kind: aeroelastic_wind
  plant: distributed
  seed: 2081537204
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    aeroelastic_wind: {meso_rms: 1.5031}
  model_errors: {excitation_scale: 1.3463, meso_slope: -2.6081, cnaphi_scale: 1.2112, estimator_gain: 1.0119, frequency_drift: 0.984}
- id: d005
  kind: aeroelastic_wind
  plant: distributed
  seed: 161853913
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    aeroelastic_wind: {meso_rms: 1.3157}
- id: d006
  kind: delay
  plant: distributed
  seed: 2067044398
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    delay: {extra_s: 0.0568}
- id: d007
  kind: delay
  plant: distributed
  seed: 985311482
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    delay: {extra_s: 0.0459}
  model_errors: {excitation_scale: 1.3129, meso_slope: -2.7925, cnaphi_scale: 1.0112, estimator_gain: 1.0128, frequency_drift: 0.9616}
- id: d008
  kind: delay
  plant: distributed
  seed: 944035880
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    delay: {extra_s: 0.0238}
- id: d009
  kind: delay
  plant: distributed
  seed: 1683814051
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    delay: {extra_s: 0.0885}
  model_errors: {excitation_scale: 2.7321, meso_slope: -3.1364, cnaphi_scale: 0.9276, estimator_gain: 0.9827, frequency_drift: 1.0063}
- id: d010
  kind: delay
  plant: distributed
  seed: 544298249
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    delay: {extra_s: 0.0328}
- id: d011
  kind: modal_shape
  plant: distributed
  seed: 1762727855
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    modal_shape: {ins_slope_factor: 1.5374}
- id: d012
  kind: modal_shape
  plant: distributed
  seed: 173151389
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    modal_shape: {ins_slope_factor: 2.816}
  model_errors: {excitation_scale: 0.3155, meso_slope: -3.0341, cnaphi_scale: 0.803, estimator_gain: 1.009, frequency_drift: 0.9668}
- id: d013
  kind: modal_shape
  plant: distributed
  seed: 5317570
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    modal_shape: {ins_slope_factor: 2.2164}
- id: d014
  kind: modal_shape
  plant: distributed
  seed: 73668854
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    modal_shape: {ins_slope_factor: 1.8964}
  model_errors: {excitation_scale: 0.9184, meso_slope: -2.8059, cnaphi_scale: 0.8403, estimator_gain: 1.0147, frequency_drift: 0.9597}
- id: d015
  kind: modal_shape
  plant: distributed
  seed: 1628368141
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    modal_shape: {ins_slope_factor: 1.7315}
- id: d016
  kind: modal_frequency
  plant: distributed
  seed: 1444388269
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    modal_frequency: {factor: 1.1141}
- id: d017
  kind: modal_frequency
  plant: distributed
  seed: 439318219
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    modal_frequency: {factor: 1.2821}
  model_errors: {excitation_scale: 0.6665, meso_slope: -3.3523, cnaphi_scale: 0.8034, estimator_gain: 1.0154, frequency_drift: 0.9879}
- id: d018
  kind: modal_frequency
  plant: distributed
  seed: 2049097151
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    modal_frequency: {factor: 1.1417}
- id: d019
  kind: modal_frequency
  plant: distributed
  seed: 1394888578
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    modal_frequency: {factor: 1.3075}
  model_errors: {excitation_scale: 1.0043, meso_slope: -2.998, cnaphi_scale: 0.9324, estimator_gain: 1.0136, frequency_drift: 0.9727}
- id: d020
  kind: modal_frequency
  plant: distributed
  seed: 556309465
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    modal_frequency: {factor: 1.2013}
- id: d021
  kind: modal_damping
  plant: distributed
  seed: 1417407157
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    modal_damping: {zeta: 7.0e-05}
- id: d022
  kind: modal_damping
  plant: distributed
  seed: 935437137
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    modal_damping: {zeta: 0.00559}
  model_errors: {excitation_scale: 1.8755, meso_slope: -2.7164, cnaphi_scale: 1.043, estimator_gain: 0.9826, frequency_drift: 1.0205}
- id: d023
  kind: modal_damping
  plant: distributed
  seed: 1829914967
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    modal_damping: {zeta: 0.00468}
- id: d024
  kind: modal_damping
  plant: distributed
  seed: 1251622856
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    modal_damping: {zeta: 0.00446}
  model_errors: {excitation_scale: 0.3464, meso_slope: -2.6428, cnaphi_scale: 1.1456, estimator_gain: 0.9975, frequency_drift: 0.965}
- id: d025
  kind: modal_damping
  plant: distributed
  seed: 1745477243
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    modal_damping: {zeta: 0.00328}
- id: d026
  kind: backlash
  plant: distributed
  seed: 178290300
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    backlash: {width_deg: 0.2761}
- id: d027
  kind: backlash
  plant: distributed
  seed: 462070913
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    backlash: {width_deg: 0.0365}
  model_errors: {excitation_scale: 0.6747, meso_slope: -2.7772, cnaphi_scale: 0.9193, estimator_gain: 0.9958, frequency_drift: 0.9667}
- id: d028
  kind: backlash
  plant: distributed
  seed: 143221327
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    backlash: {width_deg: 0.0842}
- id: d029
  kind: backlash
  plant: distributed
  seed: 1879616044
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    backlash: {width_deg: 0.1612}
  model_errors: {excitation_scale: 2.6164, meso_slope: -3.1374, cnaphi_scale: 1.0928, estimator_gain: 1.0097, frequency_drift: 0.9608}
- id: d030
  kind: backlash
  plant: distributed
  seed: 1053669660
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    backlash: {width_deg: 0.0709}
- id: d031
  kind: aeroelastic_wind+backlash
  plant: distributed
  seed: 1484973076
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    aeroelastic_wind: {meso_rms: 1.9246}
    backlash: {width_deg: 0.1807}
  model_errors: {excitation_scale: 0.4204, meso_slope: -3.3381, cnaphi_scale: 1.1589, estimator_gain: 0.9879, frequency_drift: 0.9517}
- id: d032
  kind: aeroelastic_wind+backlash
  plant: distributed
  seed: 317264896
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    aeroelastic_wind: {meso_rms: 1.6806}
    backlash: {width_deg: 0.1088}
- id: d033
  kind: aeroelastic_wind+modal_frequency
  plant: distributed
  seed: 1727804726
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    aeroelastic_wind: {meso_rms: 2.2083}
    modal_frequency: {factor: 1.3472}
  model_errors: {excitation_scale: 0.3002, meso_slope: -3.2658, cnaphi_scale: 0.9492, estimator_gain: 1.0133, frequency_drift: 0.9503}
- id: d034
  kind: aeroelastic_wind+modal_frequency
  plant: distributed
  seed: 638297399
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    aeroelastic_wind: {meso_rms: 1.3339}
    modal_frequency: {factor: 1.251}
- id: d035
  kind: delay+backlash
  plant: distributed
  seed: 1629926737
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    delay: {extra_s: 0.0782}
    backlash: {width_deg: 0.1364}
  model_errors: {excitation_scale: 0.4241, meso_slope: -3.0563, cnaphi_scale: 0.9203, estimator_gain: 0.9937, frequency_drift: 0.9986}
- id: d036
  kind: delay+backlash
  plant: distributed
  seed: 987855115
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    delay: {extra_s: 0.0513}
    backlash: {width_deg: 0.1283}
- id: d037
  kind: aeroelastic_wind+delay
  plant: distributed
  seed: 73086287
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    aeroelastic_wind: {meso_rms: 1.5773}
    delay: {extra_s: 0.0777}
  model_errors: {excitation_scale: 0.4163, meso_slope: -3.2238, cnaphi_scale: 0.8865, estimator_gain: 1.0016, frequency_drift: 1.0009}
- id: d038
  kind: aeroelastic_wind+delay
  plant: distributed
  seed: 1016496573
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    aeroelastic_wind: {meso_rms: 1.7559}
    delay: {extra_s: 0.0679}
- id: d039
  kind: none
  plant: distributed
  seed: 967877071
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects: {}
- id: d040
  kind: none
  plant: distributed
  seed: 2043732470
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects: {}
  model_errors: {excitation_scale: 1.0651, meso_slope: -3.0097, cnaphi_scale: 1.0775, estimator_gain: 0.9899, frequency_drift: 0.9997}
- id: d041
  kind: none
  plant: distributed
  seed: 1533066421
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects: {}
- id: d042
  kind: none
  plant: distributed
  seed: 971079916
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects: {}
  model_errors: {excitation_scale: 0.356, meso_slope: -2.9489, cnaphi_scale: 1.1443, estimator_gain: 1.0153, frequency_drift: 1.0139}
- id: d043
  kind: none
  plant: distributed
  seed: 578683837
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects: {}
- id: d044
  kind: none
  plant: distributed
  seed: 1028311380
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects: {}
  model_errors: {excitation_scale: 0.3001, meso_slope: -2.8143, cnaphi_scale: 1.082, estimator_gain: 0.9953, frequency_drift: 1.0166}
- id: d045
  kind: thrust_oscillation
  plant: distributed
  seed: 741076560
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects: {}
  unmodelled:
    thrust_oscillation: {frequency_hz: 4.59, amplitude_n: 11269.0}
- id: d046
  kind: thrust_oscillation
  plant: distributed
  seed: 1082971657
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects: {}
  unmodelled:
    thrust_oscillation: {frequency_hz: 4.125, amplitude_n: 3514.0}
- id: d047
  kind: thrust_oscillation
  plant: distributed
  seed: 780372740
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects: {}
  unmodelled:
    thrust_oscillation: {frequency_hz: 4.266, amplitude_n: 17547.0}
- id: d048
  kind: thrust_oscillation
  plant: distributed
  seed: 1571902999
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects: {}
  unmodelled:
    thrust_oscillation: {frequency_hz: 4.658, amplitude_n: 4729.0}
- id: d049
  kind: thrust_oscillation
  plant: distributed
  seed: 994073881
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects: {}
  unmodelled:
    thrust_oscillation: {frequency_hz: 4.511, amplitude_n: 3580.0}
- id: d050
  kind: ins_misalignment
  plant: distributed
  seed: 1601946351
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects: {}
  unmodelled:
    ins_misalignment: {deg: 1.06}
- id: d051
  kind: ins_misalignment
  plant: distributed
  seed: 1407023060
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects: {}
  unmodelled:
    ins_misalignment: {deg: 0.245}
- id: d052
  kind: ins_misalignment
  plant: distributed
  seed: 1134806433
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects: {}
  unmodelled:
    ins_misalignment: {deg: 0.227}
- id: l051
  kind: aeroelastic_wind
  plant: lumped
  seed: 48294389
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects: {}
  flown_wind: resources/flown_winds/oun20110522_meso0.8_slope-2.6.nc
  flown_wind_meso_rms: 0.8
- id: l052
  kind: aeroelastic_wind
  plant: lumped
  seed: 1090549816
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects: {}
  flown_wind: resources/flown_winds/oun20110522_meso1.3_slope-3.0.nc
  flown_wind_meso_rms: 1.3
- id: l053
  kind: aeroelastic_wind
  plant: lumped
  seed: 451948745
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects: {}
  flown_wind: resources/flown_winds/oun20110522_meso1.8_slope-3.4.nc
  flown_wind_meso_rms: 1.8
- id: l054
  kind: aeroelastic_wind+backlash
  plant: lumped
  seed: 548334786
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    backlash: {width_deg: 0.1613}
  flown_wind: resources/flown_winds/oun20130120_meso0.8_slope-3.4.nc
  flown_wind_meso_rms: 0.8
- id: l055
  kind: aeroelastic_wind+modal_frequency
  plant: lumped
  seed: 1989746083
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    modal_frequency: {factor: 1.2436}
  flown_wind: resources/flown_winds/oun20130120_meso1.3_slope-2.6.nc
  flown_wind_meso_rms: 1.3
- id: l056
  kind: aeroelastic_wind+delay
  plant: lumped
  seed: 701924916
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    delay: {extra_s: 0.0546}
  flown_wind: resources/flown_winds/oun20130120_meso1.8_slope-3.0.nc
  flown_wind_meso_rms: 1.8
- id: d053
  kind: aeroelastic_wind
  plant: distributed
  seed: 315663748
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects: {}
  flown_wind: resources/flown_winds/oun20130120_meso0.8_slope-3.4.nc
  flown_wind_meso_rms: 0.8
- id: d054
  kind: aeroelastic_wind
  plant: distributed
  seed: 1847180641
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects: {}
  flown_wind: resources/flown_winds/oun20130120_meso1.3_slope-2.6.nc
  flown_wind_meso_rms: 1.3
- id: d055
  kind: aeroelastic_wind
  plant: distributed
  seed: 1742091139
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects: {}
  flown_wind: resources/flown_winds/oun20130120_meso1.8_slope-3.0.nc
  flown_wind_meso_rms: 1.8
- id: d056
  kind: aeroelastic_wind+backlash
  plant: distributed
  seed: 121807527
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    backlash: {width_deg: 0.2099}
  flown_wind: resources/flown_winds/oun20110522_meso0.8_slope-2.6.nc
  flown_wind_meso_rms: 0.8
- id: d057
  kind: aeroelastic_wind+modal_frequency
  plant: distributed
  seed: 699115163
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    modal_frequency: {factor: 1.3747}
  flown_wind: resources/flown_winds/oun20110522_meso1.3_slope-3.0.nc
  flown_wind_meso_rms: 1.3
- id: d058
  kind: aeroelastic_wind+delay
  plant: distributed
  seed: 1109886057
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    delay: {extra_s: 0.0864}
  flown_wind: resources/flown_winds/oun20110522_meso1.8_slope-3.4.nc
  flown_wind_meso_rms: 1.8
subsets:
  ci: [l003, l027, l008, l016, l047, l031]
  half: [l001, l003, l005, l007, l009, l011, l013, l015, l017, l019, l021, l023, l025, l027, l029, l031, l033, l035, l037,
    l039, l041, l043, l045, l047, l049, d001, d003, d005, d007, d009, d011, d013, d015, d017, d019, d021, d023, d025, d027,
    d029, d031, d033, d035, d037, d039, d041, d043, d045, d047, d049, d051, l051, l053, l055, d053, d055, d057]
