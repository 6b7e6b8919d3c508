$schema: "https://json-schema.org/draft/2020-12/schema"
title: PFTM-1 telemetry meta.yaml
description: >-
  Describes the channels of a PFTM-1 telemetry directory, the sensor stations and the
  lift-off time. It holds nothing else (see docs/telemetry-format.md).
type: object
additionalProperties: false
required: [liftoff_utc, stations_m, channels]
properties:
  liftoff_utc:
    type: string
    pattern: "^[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}(\\.[0-9]+)?Z$"
    description: Lift-off time, UTC, ISO 8601 with a trailing Z; frame times count from it.
  stations_m:
    type: object
    additionalProperties: false
    required: [ins, lins, acc]
    description: Sensor stations along the body, m from the nozzle exit plane.
    properties:
      ins: {type: number, description: INS station (m).}
      lins: {type: number, description: LINS station (m).}
      acc:
        type: array
        minItems: 1
        items: {type: number}
        description: Accelerometer stations (m); acc_pitch_k and acc_yaw_k sit at the k-th (1-based).
  channels:
    type: object
    additionalProperties: false
    required: [gnc, lins, acc]
    description: One entry per channel, keyed by the level-1 group name.
    properties:
      gnc: {$ref: "#/$defs/channel", description: "GNC channel (id 1)."}
      lins: {$ref: "#/$defs/channel", description: "LINS channel (id 2)."}
      acc: {$ref: "#/$defs/channel", description: "Accelerometer channel (id 3)."}
$defs:
  channel:
    type: object
    additionalProperties: false
    required: [id, sample_rate_hz, samples_per_frame, fields]
    properties:
      id: {type: integer, minimum: 0, maximum: 255, description: Channel id byte of the frame header.}
      sample_rate_hz: {type: number, exclusiveMinimum: 0, description: Sample rate (Hz).}
      samples_per_frame: {type: integer, minimum: 1, description: Samples carried by one frame.}
      fields:
        type: array
        minItems: 1
        description: Fields of one sample, in payload order.
        items:
          type: object
          additionalProperties: false
          required: [name, units, long_name]
          properties:
            name: {type: string, pattern: "^[a-z][a-z0-9_]*$", description: Level-1 variable name.}
            units: {type: string, minLength: 1, description: UDUNITS unit string.}
            long_name: {type: string, minLength: 1, description: Human-readable description.}
