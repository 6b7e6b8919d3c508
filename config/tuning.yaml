# The TUNING campaign: drawn by workflow/scripts/make_validation_cases.py --tuning (master seed 4711, every
# 5th case of the same mix), with seeds disjoint from the frozen campaign's (config/validation.yaml).
# The verdict's inference is developed and tuned on these cases and on the blind tests, never on the frozen
# campaign. Run it like the frozen one with this file in place of config/validation.yaml.
master_seed: 4711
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
- id: tl001
  kind: aeroelastic_wind
  plant: lumped
  seed: 1474787251
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    aeroelastic_wind: {meso_rms: 0.9386}
- id: tl006
  kind: delay
  plant: lumped
  seed: 2038296456
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    delay: {extra_s: 0.071}
- id: tl011
  kind: modal_shape
  plant: lumped
  seed: 1250937444
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    modal_shape: {ins_slope_factor: 2.2835}
- id: tl016
  kind: modal_frequency
  plant: lumped
  seed: 667092416
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    modal_frequency: {factor: 1.3536}
- id: tl021
  kind: modal_damping
  plant: lumped
  seed: 995144154
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    modal_damping: {zeta: 0.00412}
- id: tl026
  kind: backlash
  plant: lumped
  seed: 1675815927
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    backlash: {width_deg: 0.0348}
- id: tl031
  kind: aeroelastic_wind+backlash
  plant: lumped
  seed: 1571482005
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    aeroelastic_wind: {meso_rms: 1.8216}
    backlash: {width_deg: 0.1988}
- id: tl036
  kind: aeroelastic_wind+modal_frequency
  plant: lumped
  seed: 473499718
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    aeroelastic_wind: {meso_rms: 2.356}
    modal_frequency: {factor: 1.3426}
- id: tl041
  kind: aeroelastic_wind+delay
  plant: lumped
  seed: 1324984017
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    aeroelastic_wind: {meso_rms: 1.8734}
    delay: {extra_s: 0.0568}
- id: tl046
  kind: none
  plant: lumped
  seed: 294799146
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects: {}
- id: td001
  kind: aeroelastic_wind
  plant: distributed
  seed: 933811084
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    aeroelastic_wind: {meso_rms: 0.8613}
- id: td006
  kind: delay
  plant: distributed
  seed: 634209590
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    delay: {extra_s: 0.0206}
- id: td011
  kind: modal_shape
  plant: distributed
  seed: 1287548744
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    modal_shape: {ins_slope_factor: 2.167}
- id: td016
  kind: modal_frequency
  plant: distributed
  seed: 523617317
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    modal_frequency: {factor: 1.2391}
- id: td021
  kind: modal_damping
  plant: distributed
  seed: 1990112231
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    modal_damping: {zeta: 0.00076}
- id: td026
  kind: backlash
  plant: distributed
  seed: 1122914862
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    backlash: {width_deg: 0.1583}
- id: td031
  kind: aeroelastic_wind+backlash
  plant: distributed
  seed: 347346240
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    aeroelastic_wind: {meso_rms: 1.8401}
    backlash: {width_deg: 0.16}
  model_errors: {excitation_scale: 1.0323, meso_slope: -3.0965, cnaphi_scale: 0.8804, estimator_gain: 0.9989, frequency_drift: 1.015}
- id: td036
  kind: delay+backlash
  plant: distributed
  seed: 2039773196
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/20110522_OUN_12Z.txt
  effects:
    delay: {extra_s: 0.0672}
    backlash: {width_deg: 0.2185}
- id: td041
  kind: none
  plant: distributed
  seed: 422263444
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects: {}
- id: td046
  kind: thrust_oscillation
  plant: distributed
  seed: 606498766
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects: {}
  unmodelled:
    thrust_oscillation: {frequency_hz: 4.146, amplitude_n: 5925.0}
- id: td051
  kind: ins_misalignment
  plant: distributed
  seed: 1132583804
  mission: config/missions/VV02.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects: {}
  unmodelled:
    ins_misalignment: {deg: 1.657}
- id: tl054
  kind: aeroelastic_wind+backlash
  plant: lumped
  seed: 324990112
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects:
    backlash: {width_deg: 0.1092}
  flown_wind: resources/flown_winds/oun20130120_meso0.8_slope-3.4.nc
  flown_wind_meso_rms: 0.8
- id: td055
  kind: aeroelastic_wind
  plant: distributed
  seed: 1003385479
  mission: config/missions/VV01.yaml
  sounding: resources/soundings/jan20_sounding.txt
  effects: {}
  flown_wind: resources/flown_winds/oun20130120_meso1.8_slope-3.0.nc
  flown_wind_meso_rms: 1.8
subsets:
  ci: [tl001]
