$schema: "https://json-schema.org/draft/2020-12/schema"
title: swarmkit workflow configuration
description: Validated at start-up by the Snakefile; unknown keys are rejected everywhere.
type: object
additionalProperties: false
required: [root_seed, cases, datasets, model1, desired, optimize, benchmark]

$defs:
  dataset:
    type: object
    additionalProperties: false
    required: [runs, arena]
    properties:
      runs: {type: integer, minimum: 1, description: number of simulation runs}
      arena: {type: string, minLength: 1, description: "square20 | square10 | random | path to a wall file"}
      shards: {type: integer, minimum: 1, default: 1, description: jobs the dataset is split into}
  case_override:
    type: object
    additionalProperties: false
    properties:
      duration: {type: number, exclusiveMinimum: 0}
      train_max_robots: {type: integer, minimum: 1}
      benchmark_robots: {type: integer, minimum: 1}
      params:
        type: object
        additionalProperties: {type: number}

properties:
  root_seed: {type: integer, minimum: 0}
  cases:
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: string}
  case_overrides:
    type: object
    default: {}
    additionalProperties: {$ref: "#/$defs/case_override"}
  datasets:
    type: object
    additionalProperties: false
    required: [train, vs1, vs2, vs3]
    properties:
      train: {$ref: "#/$defs/dataset"}
      vs1: {$ref: "#/$defs/dataset"}
      vs2: {$ref: "#/$defs/dataset"}
      vs3: {$ref: "#/$defs/dataset"}
  model1:
    type: object
    additionalProperties: false
    properties:
      epochs: {type: integer, minimum: 1, default: 1}
      batch_size: {type: integer, minimum: 1, default: 32}
      record_every: {type: integer, minimum: 1, default: 10}
      threads: {type: integer, minimum: 1, default: 2}
  desired:
    type: object
    additionalProperties: false
    properties:
      method: {enum: [auto, exhaustive, ga], default: auto}
  optimize:
    type: object
    additionalProperties: false
    properties:
      population: {type: integer, minimum: 2, default: 20}
      generations: {type: integer, minimum: 1, default: 500}
      epsilon: {type: number, minimum: 0, maximum: 0.125, default: 0.0}
  benchmark:
    type: object
    additionalProperties: false
    properties:
      runs: {type: integer, minimum: 1, default: 100}
      random_policies: {type: integer, minimum: 1, default: 100}
      runs_per_random_policy: {type: integer, minimum: 1, default: 1}
  figures:
    type: object
    additionalProperties: false
    properties:
      formats:
        type: array
        items: {enum: [png, pdf, svg]}
        default: [png, pdf]
