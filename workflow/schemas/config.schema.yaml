$schema: "https://json-schema.org/draft/2020-12/schema"
description: Configuration of the Meyer et al. (2010) reproduction workflow.
type: object
additionalProperties: false
required: [integrator, model, protocols, passive, fixed_end, desmin_study, sensitivity, length_tension, mesh_check, figures]
definitions:
  seeds:
    type: integer
    minimum: 1
    maximum: 1000
    description: number of seeds, 1..n
  study_seeds:
    type: object
    additionalProperties: false
    required: [seeds]
    properties:
      seeds: {$ref: "#/definitions/seeds"}
  style:
    type: object
    additionalProperties: false
    properties:
      dpi: {type: integer, minimum: 30, maximum: 1200}
      font_size: {type: number, exclusiveMinimum: 0}
      width_in: {type: number, exclusiveMinimum: 0}
      height_in: {type: number, exclusiveMinimum: 0}
      wt_color: {type: string}
      null_color: {type: string}
      marker_size: {type: number, exclusiveMinimum: 0}
      line_width: {type: number, exclusiveMinimum: 0}
      capsize: {type: number, minimum: 0}
      seed: {type: integer, minimum: 1}
      zdisk_step: {type: integer, minimum: 1}
      log_x: {type: boolean}
      colors:
        type: object
        additionalProperties: false
        properties:
          random: {type: string}
          ecm: {type: string}
          central: {type: string}
          nearest_ecm: {type: string}
properties:
  reduced:
    type: string
    minLength: 1
    description: >-
      set by a configuration that cuts its study's design (a smoke test's mesh, fewer seeds, a
      subset of the runs): what it cuts. Every results page then says so under its title
      (fiber.studies.reduced); unset for a full configuration
  targets:
    type: array
    items: {type: string, enum: [reproduction, global_sensitivity, scale, scale_large, eccentric]}
    uniqueItems: true
    minItems: 1
    description: what `snakemake` builds by default; the paper's reproduction unless set
  global_sensitivity:
    type: object
    additionalProperties: false
    required: [enabled]
    properties:
      enabled: {type: boolean}
      factors:
        description: all, or a list of fiber.studies.global_sensitivity.factors.NAMES
        oneOf:
          - {type: string, enum: [all]}
          - {type: array, items: {type: string}, uniqueItems: true, minItems: 2}
      seeds: {$ref: "#/definitions/seeds"}
      morris:
        type: object
        additionalProperties: false
        properties:
          trajectories: {type: integer, minimum: 2, maximum: 1000}
          levels: {type: integer, minimum: 2, maximum: 20}
          seed: {type: integer, minimum: 0}
      sobol:
        type: object
        additionalProperties: false
        properties:
          enabled: {type: boolean}
          base_samples: {type: integer, minimum: 2, description: a power of 2}
          factors:
            description: auto (the leading n_factors of the screening), or a list of factor names
            oneOf:
              - {type: string, enum: [auto]}
              - {type: array, items: {type: string}, uniqueItems: true, minItems: 2}
          n_factors: {type: integer, minimum: 2}
          seed: {type: integer, minimum: 0}
      calibration:
        type: object
        additionalProperties: false
        properties:
          enabled: {type: boolean}
          seeds: {$ref: "#/definitions/seeds"}
          seed: {type: integer, minimum: 0, description: seed of the optimiser}
          candidates: {type: integer, minimum: 0, maximum: 20, description: sampled sets checked beside the proposal}
  scale_study:
    type: object
    additionalProperties: false
    required: [enabled]
    description: the scale study (fiber.studies.scale, docs/explanation/conjectures.md); config/scale.yaml enables it
    properties:
      enabled: {type: boolean}
      planar:
        description: myofibril counts of the planar sheets
        type: array
        items: {type: integer, minimum: 2}
        uniqueItems: true
      hexagonal:
        description: myofibril counts of the hexagonal bundles
        type: array
        items: {type: integer, minimum: 2}
        uniqueItems: true
      n_sarcomeres: {type: integer, minimum: 2}
      seeds: {$ref: "#/definitions/seeds"}
      fractions:
        type: array
        items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
        uniqueItems: true
      placements:
        type: array
        items: {type: string, enum: [random, ecm, central]}
        uniqueItems: true
      ecm_interfaces: {type: boolean}
      large:
        description: the opt-in target scale_large (wild type and null fixed-end)
        type: object
        additionalProperties: false
        required: [n_myofibrils, n_sarcomeres]
        properties:
          geometry: {type: string, enum: [planar, hexagonal]}
          n_myofibrils: {type: integer, minimum: 2}
          n_sarcomeres: {type: integer, minimum: 2}
          seeds:
            type: array
            items: {type: integer, minimum: 0}
            minItems: 1
            uniqueItems: true
  eccentric_study:
    type: object
    additionalProperties: false
    required: [enabled]
    description: the eccentric study (fiber.studies.eccentric, docs/explanation/injury.md); config/eccentric.yaml enables it
    properties:
      enabled: {type: boolean}
      n_myofibrils: {type: integer, minimum: 2}
      n_sarcomeres: {type: integer, minimum: 2}
      seeds: {$ref: "#/definitions/seeds"}
      protocol:
        description: fiber.model.protocols.Eccentric fields (checked by fiber.studies.eccentric.EccentricStudy)
        type: [object, "null"]
      strains:
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 0.6}
        uniqueItems: true
        minItems: 1
      speeds_L_per_s:
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 10}
        uniqueItems: true
        minItems: 1
      fractions:
        type: array
        items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
        uniqueItems: true
      placements:
        type: array
        items: {type: string, enum: [random, ecm, central]}
        uniqueItems: true
      damage_controls:
        description: damage fractions of the wild-type and null control runs (0 = the law off)
        type: array
        items: {type: number, minimum: 0, maximum: 1}
        uniqueItems: true
  integrator:
    type: string
    description: integrator name passed to fiber.simulate (checked against fiber.numerics.solvers.INTEGRATORS in workflow/rules/common.smk)
  model:
    type: [object, "null"]
    description: overrides of fiber.Params fields (checked by fiber.Params.create)
  protocols:
    type: object
    additionalProperties: false
    required: [passive, fixed_end]
    properties:
      passive:
        type: object
        description: fiber.PassiveStretch fields (checked by fiber.PassiveStretch.create)
      fixed_end:
        type: object
        description: fiber.FixedEnd fields (checked by fiber.FixedEnd.create)
  passive: {$ref: "#/definitions/study_seeds"}
  fixed_end: {$ref: "#/definitions/study_seeds"}
  desmin_study:
    type: object
    additionalProperties: false
    required: [enabled, fractions, placements, seeds]
    properties:
      enabled: {type: boolean}
      fractions:
        type: array
        items: {type: number}
        uniqueItems: true
        minItems: 1
        description: an empty list would leave the desmin aggregate nothing to compute; use enabled false
      placements:
        type: array
        items: {type: string}
        uniqueItems: true
        minItems: 1
      ecm_interfaces:
        type: boolean
        description: also run exactly the links of the two ECM interfaces (finding 12); default true
      seeds: {$ref: "#/definitions/seeds"}
  sensitivity:
    type: object
    additionalProperties: false
    required: [enabled, parameters, change, seeds]
    properties:
      enabled: {type: boolean}
      parameters:
        oneOf:
          - {type: string, enum: [all]}
          - {type: array, items: {type: string}, uniqueItems: true, minItems: 1}
      change: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
      seeds: {$ref: "#/definitions/seeds"}
  length_tension:
    type: object
    additionalProperties: false
    required: [enabled, sl_activation_um, seeds]
    properties:
      enabled: {type: boolean}
      sl_activation_um:
        type: array
        items: {type: number, exclusiveMinimum: 1.0, exclusiveMaximum: 6.0}
        uniqueItems: true
        minItems: 1
      seeds: {$ref: "#/definitions/seeds"}
  mesh_check:
    type: object
    additionalProperties: false
    required: [enabled, scales, seeds]
    properties:
      enabled: {type: boolean}
      scales:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        uniqueItems: true
        minItems: 1
      seeds: {$ref: "#/definitions/seeds"}
  figures:
    type: object
    additionalProperties: false
    required: [common]
    properties:
      common: {$ref: "#/definitions/style"}
      fig2: {$ref: "#/definitions/style"}
      fig3: {$ref: "#/definitions/style"}
      fig4: {$ref: "#/definitions/style"}
      fig5: {$ref: "#/definitions/style"}
      fig6: {$ref: "#/definitions/style"}
      fig7: {$ref: "#/definitions/style"}
      length_tension: {$ref: "#/definitions/style"}
