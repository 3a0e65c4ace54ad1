$schema: "https://json-schema.org/draft/2020-12/schema"
title: swarmkit workflow configuration
description: >-
  Validated at start-up by the Snakefile (workflow/rules/common.smk), which fills these defaults; unknown keys
  are rejected everywhere. Every default here equals the default of its swarmkit.steps.<step>.Settings field
  (tests/test_settings.py).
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
      engine: {enum: [numba, pymunk], default: numba, description: "simulation engine (pymunk: rigid discs)"}
  case_override:
    type: object
    additionalProperties: false
    properties:
      duration: {type: number, exclusiveMinimum: 0}
      train_max_robots: {type: integer, minimum: 1}
      benchmark_robots: {type: integer, minimum: 1}
      params:
        type: object
        description: controller parameters; their names are checked against the case module at start-up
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
      vs4: {$ref: "#/$defs/dataset", description: "sim-to-sim validation set (engine pymunk); optional"}
  model1:
    type: object
    additionalProperties: false
    properties:
      epochs: {type: integer, minimum: 1, default: 10}
      batch_size: {type: integer, minimum: 1, default: 32}
      record_every: {type: integer, minimum: 1, default: 10}
      threads: {type: integer, minimum: 1, default: 1}
  desired:
    type: object
    additionalProperties: false
    properties:
      method: {enum: [auto, exhaustive, ga], default: auto}
      query: {enum: [binary, fractions, mixture], default: fractions}
      members: {type: integer, minimum: 1, default: 15, description: "networks of the S_des confidence rule, Model 1 included (1: Model 1 alone)"}
      confidence: {type: number, minimum: 0.5, exclusiveMaximum: 1, default: 0.99, description: "one-sided level of the confidence rule"}
  optimize:
    type: object
    additionalProperties: false
    properties:
      population: {type: integer, minimum: 2, default: 20}
      generations: {type: integer, minimum: 1, default: 500}
      epsilon: {type: number, minimum: 0, maximum: 0.125, default: 0.0}
      method: {enum: [ga, exact], default: ga}
      blind_spots:
        type: object
        additionalProperties: false
        properties:
          pin: {type: boolean, default: true}
          delta: {type: number, minimum: 0, maximum: 1, default: 0.05}
  benchmark:
    type: object
    additionalProperties: false
    properties:
      runs: {type: integer, minimum: 1, default: 100}
      random_policies: {type: integer, minimum: 1, default: 100}
      runs_per_random_policy: {type: integer, minimum: 1, default: 1}
      threads:
        type: integer
        minimum: 1
        default: 1
        description: "threads of each benchmark job (numba threads, or pymunk worker processes); results do not
          depend on it. 1: on -j2 a 2-thread job waits for two free cores at once, which the 1-thread evolutions
          rarely leave"
  inspect:
    type: object
    default: {}
    additionalProperties: false
    description: swarmkit inspect (policy heat map, transition graph); see docs/inspect.md
    properties:
      threshold:
        description: edges drawn above this probability (a number for every case, or a mapping case -> number)
        oneOf:
          - {type: number, minimum: 0, exclusiveMaximum: 1}
          - {type: object, additionalProperties: {type: number, minimum: 0, exclusiveMaximum: 1}}
        default: {A: 0.01, B1: 0.02, B2: 0.02, C: 0.05}
      layout: {enum: [circular, shell, spring, kamada-kawai], default: circular}
  evolution:
    type: object
    default: {}
    additionalProperties: false
    description: standard and model-based hybrid evolution (Fig. 11) and the evolved benchmark
    properties:
      standard_reps: {type: integer, minimum: 1, default: 3, description: standard evolutions per case}
      model_based_reps: {type: integer, minimum: 0, default: 3, description: hybrid evolutions per case}
      generations:
        description: "generations per case (a number for every case, or a mapping case -> number; absent: the
          case module's, paper Fig. 11: A and C 100, B1 and B2 300)"
        type: [integer, object]
        minimum: 1
        additionalProperties: {type: integer, minimum: 1}
      population: {type: integer, minimum: 2, default: 100}
      reruns: {type: integer, minimum: 1, default: 5, description: simulations per individual and generation}
      robots:
        type: array
        items: {type: integer, minimum: 1}
        minItems: 2
        maxItems: 2
        default: [10, 19]
        description: swarm sizes [lo, hi], inclusive
      arena: {type: string, minLength: 1, default: square20}
      pr_population: {type: integer, minimum: 2, default: 20}
      pr_generations: {type: integer, minimum: 0, default: 500}
      model1_lr: {type: number, exclusiveMinimum: 0, default: 1.0e-3}
      model1_batch_size: {type: integer, minimum: 1, default: 256}
      pr_method: {enum: [exact, ga], default: exact, description: the hybrid's PageRank optimiser}
      desired_generations: {type: integer, minimum: 0, default: 100, description: "generations of the hybrid's S_des GA (C)"}
      model1_max_samples: {type: integer, minimum: 1, default: 50000, description: Model 1 samples per pass}
      trig_resync:
        type: integer
        minimum: 1
        default: 20
        description: "steps between exact recomputations of the headings' cos/sin in the evolutions (1: every
          step, the exact path; N > 1: rotated in between, about 10 % faster for B and C, other bits, same
          statistics: docs/fidelity.md, V10)"
      threads: {type: integer, minimum: 1, default: 1, description: "threads of each evolution job (results do not depend on them)"}
  online:
    type: object
    additionalProperties: false
    description: online learning (Fig. 12); leave it out to skip the figure
    required: [cases, threads]
    properties:
      cases:
        type: array
        items: {type: string, enum: [A, B1]}
        description: cases with online learning (the paper's A and B1)
      runs: {type: integer, minimum: 1, default: 10, description: runs per variant}
      robots: {type: integer, minimum: 1, default: 30}
      duration: {type: number, exclusiveMinimum: 0, default: 200.0, description: "simulated time per run, s"}
      arena: {type: string, enum: [square20, square10], default: square20}
      nelder_mead:
        type: object
        additionalProperties: false
        properties:
          iterations: {type: integer, minimum: 1, default: 10, description: iterations per optimisation}
          xatol: {type: number, minimum: 0, default: 1.0e-8}
          fatol: {type: number, minimum: 0, default: 1.0e-8}
      threads: {type: integer, minimum: 1, description: threads of each online job}
