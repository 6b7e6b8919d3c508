$schema: "https://json-schema.org/draft/2020-12/schema"
title: postflight frozen validation campaign
description: The case list of the validation campaign (config/validation.yaml, written once by workflow/scripts/make_validation_cases.py) and the analysis settings every case runs with.
type: object
additionalProperties: false
required: [master_seed, analysis, nuisance, sizes, zeta_ref, cases]
$defs:
  hypothesis:
    type: object
    description: Fit settings of one hypothesis (as in config/config.yaml).
    additionalProperties: false
    required: [bounds, grid, ensemble]
    properties:
      bounds: {type: array, items: {type: number}, minItems: 2, maxItems: 2, description: Search bounds of the hypothesis parameter (its own unit).}
      grid: {type: integer, minimum: 3, description: Number of parameter values simulated in the first fit pass.}
      ensemble: {type: integer, minimum: 1, description: Stochastic realisations per parameter value.}
properties:
  master_seed: {type: integer, description: Seed of the generator script that drew the cases (documentation; the cases below are the truth).}
  analysis:
    type: object
    description: The analysis settings of every case (replacing the sections of the workflow configuration they name).
    additionalProperties: false
    required: [config, members, hypotheses]
    properties:
      config: {type: string, description: Workflow configuration the analysis starts from (relative to the working directory).}
      members: {type: integer, minimum: 1, description: Ensemble size of the reconstruction and the verdict.}
      hypotheses:
        type: object
        description: Fit settings per hypothesis, replacing those of the configuration.
        additionalProperties: {$ref: "#/$defs/hypothesis"}
  nuisance: {type: number, minimum: 0, maximum: 3, description: Scenario nuisance scale of every case (1).}
  zeta_ref: {type: number, exclusiveMinimum: 0, description: Reference first-mode damping ratio of the damping sizes (1).}
  sizes:
    type: object
    description: Per cause, the campaign range of its size (for the per-size breakdown).
    additionalProperties:
      type: object
      description: Size range of one cause.
      additionalProperties: false
      required: [parameter, low, high, scale]
      properties:
        parameter: {type: string, description: Scenario parameter of the cause.}
        low: {type: number, exclusiveMinimum: 0, description: Lower size (the size's unit).}
        high: {type: number, exclusiveMinimum: 0, description: Upper size (the size's unit).}
        scale: {enum: [value, factor, damping_loss], description: "Size of a value: the value; factor: factor - 1; damping_loss: 1 - zeta / zeta_ref."}
  subsets:
    type: object
    description: Named subsets of case ids (e.g. ci, run by the integration test).
    additionalProperties: {type: array, items: {type: string}, minItems: 1, description: Case ids.}
  cases:
    type: array
    minItems: 1
    description: The frozen cases.
    items:
      type: object
      description: One case (becomes one scenario file).
      additionalProperties: false
      required: [id, kind, plant, seed, mission, sounding, effects]
      properties:
        id: {type: string, pattern: "^[a-z]{1,2}[0-9]{3}$", description: Case identifier (plant letter and number).}
        kind: {type: string, description: What the case hides (a cause, a pair joined by +, none, an unmodelled effect).}
        plant: {enum: [lumped, distributed], description: Synthetic world of the truth.}
        seed: {type: integer, minimum: 0, description: Scenario seed (never a blind-test or development seed).}
        mission: {type: string, description: Mission file.}
        sounding: {type: string, description: The sounding handed to the analysts.}
        flown_wind: {type: string, description: Wind profile the truth flies (scenario flown_wind.sounding); its meso-scale wind is the aeroelastic_wind cause.}
        flown_wind_meso_rms: {type: number, minimum: 0, description: "Band RMS of the flown profile's meso-scale component (m/s, the profile's meso_rms_m_s attribute): the aeroelastic_wind size of the case."}
        effects:
          type: object
          description: Hidden listed causes (scenario effects, same keys).
          additionalProperties: {type: object, description: "One cause: {parameter: value}."}
        model_errors: {type: object, description: Scenario model_errors (distributed plant).}
        unmodelled: {type: object, description: Scenario unmodelled effects.}
