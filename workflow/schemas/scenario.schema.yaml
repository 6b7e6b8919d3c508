$schema: "https://json-schema.org/draft/2020-12/schema"
title: postflight synthetic-flight scenario
description: The truth of one synthetic flight. It lives outside the analysis inputs; only `postflight synth` and the report's scorecard read it.
type: object
additionalProperties: false
required: [mission, seed, sounding, nuisance, effects]
properties:
  mission: {type: string, description: Mission file whose flight is synthesised (relative to the working directory or to this file).}
  seed: {type: integer, minimum: 0, description: Every random draw of the synthetic flight derives from it.}
  sounding: {type: string, description: The sounding handed to the analysts.}
  nuisance: {type: number, minimum: 0, maximum: 3, description: Scale of the realistic deviations of the truth from the pre-flight model (0 = none).}
  effects:
    type: object
    description: Zero or more hidden effects.
    additionalProperties: false
    properties:
      aeroelastic_wind:
        type: object
        description: Truth wind gets a meso-scale component that the modes feel aero-elastically.
        additionalProperties: false
        required: [meso_rms]
        properties:
          meso_rms: {type: number, minimum: 0, description: Band RMS 50-2000 m per horizontal component (m/s).}
      delay:
        type: object
        description: Extra pure delay in the TVC chain.
        additionalProperties: false
        required: [extra_s]
        properties:
          extra_s: {type: number, minimum: 0, description: Extra delay (s).}
      modal_shape:
        type: object
        description: First-mode slope at the INS.
        additionalProperties: false
        required: [ins_slope_factor]
        properties:
          ins_slope_factor: {type: number, exclusiveMinimum: 0, description: Factor on the FEM slope (1).}
      modal_frequency:
        type: object
        description: First-mode frequency over the whole flight.
        additionalProperties: false
        required: [factor]
        properties:
          factor: {type: number, exclusiveMinimum: 0, description: Factor on the FEM frequency (1).}
      modal_damping:
        type: object
        description: First-mode structural damping.
        additionalProperties: false
        required: [zeta]
        properties:
          zeta: {type: number, minimum: 0, description: Damping ratio (1).}
      backlash:
        type: object
        description: Actuator backlash.
        additionalProperties: false
        required: [width_deg]
        properties:
          width_deg: {type: number, minimum: 0, description: Total width (degree).}
