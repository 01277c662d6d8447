# Generated from fiber.studies.config.WorkflowConfig; do not edit. Regenerate with
#   python -m fiber.studies.config --schema > workflow/schemas/config.schema.yaml
$schema: https://json-schema.org/draft/2020-12/schema
$defs:
  CalibrationBlock:
    additionalProperties: false
    description: '``global_sensitivity.calibration``: a set proposed from every point, checked by simulation.'
    properties:
      enabled:
        default: true
        type: boolean
      seeds:
        default: 10
        description: number of seeds, 1..n
        maximum: 1000
        minimum: 1
        type: integer
      seed:
        default: 1
        description: seed of the optimiser
        minimum: 0
        type: integer
      candidates:
        default: 3
        description: sampled sets checked beside the proposal
        maximum: 20
        minimum: 0
        type: integer
    type: object
  DesminBlock:
    additionalProperties: false
    description: '``desmin_study``: Fig 7, partial desmin contents x placements.'
    properties:
      enabled:
        type: boolean
      fractions:
        description: 'partial contents; an empty list would leave the desmin aggregate nothing to compute:
          use enabled false'
        items:
          description: fraction of the desmin links (0, 1)
          exclusiveMaximum: 1
          exclusiveMinimum: 0
          type: number
        minItems: 1
        type: array
        uniqueItems: true
      placements:
        items:
          enum:
          - random
          - ecm
          - central
          type: string
        minItems: 1
        type: array
        uniqueItems: true
      ecm_interfaces:
        default: true
        description: also run exactly the links of the two ECM interfaces (finding 12)
        type: boolean
      seeds:
        description: number of seeds, 1..n
        maximum: 1000
        minimum: 1
        type: integer
    required:
    - enabled
    - fractions
    - placements
    - seeds
    type: object
  EccentricBlock:
    additionalProperties: false
    description: '``eccentric_study``: repeated lengthening contractions of wild type, null and the Fig
      7

      partial contents; strains, speeds and damage fractions share the protocol''s ranges.'
    properties:
      enabled:
        default: false
        description: run this study
        type: boolean
      n_myofibrils:
        default: 5
        description: myofibrils in parallel (no upper cap, as n_sarcomeres)
        minimum: 2
        type: integer
      n_sarcomeres:
        default: 100
        description: 'sarcomeres in series per myofibril (no upper cap: the solver''s memory estimate
          is checked before a run)'
        minimum: 2
        type: integer
      seeds:
        default: 10
        description: number of seeds, 1..n
        maximum: 1000
        minimum: 1
        type: integer
      protocol:
        anyOf:
        - additionalProperties: true
          type: object
        - type: 'null'
        description: fiber.model.protocols.Eccentric fields; strain and speed here are those of the content
          and control series
      strains:
        anyOf:
        - description: grid strains; default the protocol's
          items:
            description: lengthening per contraction [fraction of the starting fiber length]
            exclusiveMinimum: 0
            maximum: 0.6
            type: number
          minItems: 1
          type: array
          uniqueItems: true
        - type: 'null'
      speeds_L_per_s:
        anyOf:
        - description: grid speeds; default the protocol's
          items:
            description: lengthening (and return) speed [starting fiber lengths/s]
            exclusiveMinimum: 0
            maximum: 10
            type: number
          minItems: 1
          type: array
          uniqueItems: true
        - type: 'null'
      fractions:
        default: []
        items:
          description: fraction of the desmin links (0, 1)
          exclusiveMaximum: 1
          exclusiveMinimum: 0
          type: number
        minItems: 0
        type: array
        uniqueItems: true
      placements:
        default:
        - random
        - ecm
        - central
        items:
          enum:
          - random
          - ecm
          - central
          type: string
        minItems: 0
        type: array
        uniqueItems: true
      damage_controls:
        default: []
        description: damage fractions of the wild-type and null control runs (0 = the law off)
        items:
          description: active capacity a sarcomere loses per contraction in which it passes damage_sl_um
            [fraction of what it has left] (M-22; 0 = no damage)
          maximum: 1
          minimum: 0
          type: number
        minItems: 0
        type: array
        uniqueItems: true
    type: object
  FigureColors:
    additionalProperties: false
    description: Colours of the Fig 7 placements (names, '#rrggbb' or grey levels; checked by matplotlib).
    properties:
      random:
        anyOf:
        - type: string
        - type: 'null'
      ecm:
        anyOf:
        - type: string
        - type: 'null'
      central:
        anyOf:
        - type: string
        - type: 'null'
      nearest_ecm:
        anyOf:
        - type: string
        - type: 'null'
    type: object
  FigureStyle:
    additionalProperties: false
    description: The style of one figure; unset keys keep the common block's or the figure's default.
    properties:
      dpi:
        anyOf:
        - maximum: 1200
          minimum: 30
          type: integer
        - type: 'null'
      font_size:
        anyOf:
        - exclusiveMinimum: 0
          type: number
        - type: 'null'
      width_in:
        anyOf:
        - exclusiveMinimum: 0
          type: number
        - type: 'null'
      height_in:
        anyOf:
        - exclusiveMinimum: 0
          type: number
        - type: 'null'
      wt_color:
        anyOf:
        - type: string
        - type: 'null'
      null_color:
        anyOf:
        - type: string
        - type: 'null'
      marker_size:
        anyOf:
        - exclusiveMinimum: 0
          type: number
        - type: 'null'
      line_width:
        anyOf:
        - exclusiveMinimum: 0
          type: number
        - type: 'null'
      capsize:
        anyOf:
        - minimum: 0
          type: number
        - type: 'null'
      seed:
        anyOf:
        - minimum: 1
          type: integer
        - type: 'null'
        description: the run drawn
      zdisk_step:
        anyOf:
        - minimum: 1
          type: integer
        - type: 'null'
      log_x:
        anyOf:
        - type: boolean
        - type: 'null'
      colors:
        anyOf:
        - $ref: '#/$defs/FigureColors'
        - type: 'null'
    type: object
  Figures:
    additionalProperties: false
    description: '``figures``: ``common`` applies to every figure, a figure''s own block overrides it.'
    properties:
      common:
        $ref: '#/$defs/FigureStyle'
      fig2:
        anyOf:
        - $ref: '#/$defs/FigureStyle'
        - type: 'null'
      fig3:
        anyOf:
        - $ref: '#/$defs/FigureStyle'
        - type: 'null'
      fig4:
        anyOf:
        - $ref: '#/$defs/FigureStyle'
        - type: 'null'
      fig5:
        anyOf:
        - $ref: '#/$defs/FigureStyle'
        - type: 'null'
      fig6:
        anyOf:
        - $ref: '#/$defs/FigureStyle'
        - type: 'null'
      fig7:
        anyOf:
        - $ref: '#/$defs/FigureStyle'
        - type: 'null'
      length_tension:
        anyOf:
        - $ref: '#/$defs/FigureStyle'
        - type: 'null'
    required:
    - common
    type: object
  GlobalBlock:
    additionalProperties: false
    description: '``global_sensitivity``: Morris screening, Sobol indices and a joint calibration.'
    properties:
      enabled:
        default: false
        description: run this study
        type: boolean
      factors:
        anyOf:
        - const: all
          type: string
        - description: names of fiber.studies.global_sensitivity.factors.NAMES
          items:
            type: string
          minItems: 2
          type: array
          uniqueItems: true
        default: all
        description: all, or a list of fiber.studies.global_sensitivity.factors.NAMES
      seeds:
        default: 2
        description: seeds per point (1..n), common to all points
        maximum: 1000
        minimum: 1
        type: integer
      morris:
        $ref: '#/$defs/MorrisBlock'
        default:
          trajectories: 5
          levels: 4
          seed: 1
      sobol:
        $ref: '#/$defs/SobolBlock'
        default:
          enabled: true
          base_samples: 16
          factors: auto
          seed: 1
      calibration:
        $ref: '#/$defs/CalibrationBlock'
        default:
          enabled: true
          seeds: 10
          seed: 1
          candidates: 3
    type: object
  LargeFiber:
    additionalProperties: false
    description: '``scale_study.large``: the opt-in target scale_large (wild type and null fixed-end).'
    properties:
      geometry:
        default: hexagonal
        description: 'cross-section: the paper''s planar sheet of myofibril rows between two ECM rows,
          or a 3D hexagonal bundle ringed by ECM rows (M-19)'
        enum:
        - planar
        - hexagonal
        type: string
      n_myofibrils:
        description: myofibrils in parallel (no upper cap, as n_sarcomeres)
        minimum: 2
        type: integer
      n_sarcomeres:
        description: 'sarcomeres in series per myofibril (no upper cap: the solver''s memory estimate
          is checked before a run)'
        minimum: 2
        type: integer
      seeds:
        default:
        - 1
        items:
          minimum: 0
          type: integer
        minItems: 1
        type: array
        uniqueItems: true
    required:
    - n_myofibrils
    - n_sarcomeres
    type: object
  LengthTensionBlock:
    additionalProperties: false
    description: '``length_tension``: fixed-end stress against the mean SL at activation.'
    properties:
      enabled:
        type: boolean
      sl_activation_um:
        items:
          description: mean SL at activation [um]
          exclusiveMaximum: 6.0
          exclusiveMinimum: 1.0
          type: number
        minItems: 1
        type: array
        uniqueItems: true
      seeds:
        description: number of seeds, 1..n
        maximum: 1000
        minimum: 1
        type: integer
    required:
    - enabled
    - sl_activation_um
    - seeds
    type: object
  MeshCheckBlock:
    additionalProperties: false
    description: '``mesh_check``: myofibrils and sarcomeres both scaled (0.5 -> 5 x 100 of 10 x 200).'
    properties:
      enabled:
        type: boolean
      scales:
        description: mesh scales; scale 1 (the fixed-end runs) is always compared
        items:
          exclusiveMinimum: 0
          type: number
        minItems: 1
        type: array
        uniqueItems: true
      seeds:
        description: number of seeds, 1..n
        maximum: 1000
        minimum: 1
        type: integer
    required:
    - enabled
    - scales
    - seeds
    type: object
  MorrisBlock:
    additionalProperties: false
    description: '``global_sensitivity.morris``: the screening, trajectories x (factors + 1) points.'
    properties:
      trajectories:
        default: 5
        maximum: 1000
        minimum: 2
        type: integer
      levels:
        default: 4
        maximum: 20
        minimum: 2
        type: integer
      seed:
        default: 1
        description: seed of the sample
        minimum: 0
        type: integer
    type: object
  Protocols:
    additionalProperties: false
    description: '``protocols``: fields of fiber.PassiveStretch and fiber.FixedEnd (checked by their create).'
    properties:
      passive:
        additionalProperties: true
        type: object
      fixed_end:
        additionalProperties: true
        type: object
    required:
    - passive
    - fixed_end
    type: object
  ScaleBlock:
    additionalProperties: false
    description: '``scale_study``: the paper''s design on planar sheets and hexagonal bundles of growing
      size.'
    properties:
      enabled:
        default: false
        description: run this study
        type: boolean
      planar:
        default: []
        description: myofibril counts of the planar sheets
        items:
          description: myofibrils in parallel (no upper cap, as n_sarcomeres)
          minimum: 2
          type: integer
        minItems: 0
        type: array
        uniqueItems: true
      hexagonal:
        default: []
        description: myofibril counts of the hexagonal bundles
        items:
          description: myofibrils in parallel (no upper cap, as n_sarcomeres)
          minimum: 2
          type: integer
        minItems: 0
        type: array
        uniqueItems: true
      n_sarcomeres:
        anyOf:
        - description: 'sarcomeres in series per myofibril (no upper cap: the solver''s memory estimate
            is checked before a run)'
          minimum: 2
          type: integer
        - type: 'null'
        description: sarcomeres of every fiber; default the model's
      seeds:
        default: 10
        description: number of seeds, 1..n
        maximum: 1000
        minimum: 1
        type: integer
      fractions:
        default:
        - 0.01
        - 0.1
        - 0.5
        items:
          description: fraction of the desmin links (0, 1)
          exclusiveMaximum: 1
          exclusiveMinimum: 0
          type: number
        minItems: 0
        type: array
        uniqueItems: true
      placements:
        default:
        - ecm
        - random
        - central
        items:
          enum:
          - random
          - ecm
          - central
          type: string
        minItems: 0
        type: array
        uniqueItems: true
      ecm_interfaces:
        default: true
        description: also exactly the fiber's ECM links (finding 12)
        type: boolean
      large:
        anyOf:
        - $ref: '#/$defs/LargeFiber'
        - type: 'null'
    type: object
  SeedsBlock:
    additionalProperties: false
    description: '``passive`` and ``fixed_end``: the seeds of the two studies every other one reuses.'
    properties:
      seeds:
        description: number of seeds, 1..n
        maximum: 1000
        minimum: 1
        type: integer
    required:
    - seeds
    type: object
  SensitivityBlock:
    additionalProperties: false
    description: '``sensitivity``: Table 1, each parameter changed up and down by ``change``.'
    properties:
      enabled:
        type: boolean
      parameters:
        anyOf:
        - const: all
          type: string
        - items:
            type: string
          minItems: 1
          type: array
          uniqueItems: true
        description: all, or a list of fiber.studies.paper.sensitivity.NAMES
      change:
        description: relative change of each parameter
        exclusiveMaximum: 1
        exclusiveMinimum: 0
        type: number
      seeds:
        description: number of seeds, 1..n
        maximum: 1000
        minimum: 1
        type: integer
    required:
    - enabled
    - parameters
    - change
    - seeds
    type: object
  SobolBlock:
    additionalProperties: false
    description: '``global_sensitivity.sobol``: first and total indices, base_samples x (factors + 2)
      points.'
    properties:
      enabled:
        default: true
        type: boolean
      base_samples:
        default: 16
        description: a power of 2
        minimum: 2
        type: integer
      factors:
        anyOf:
        - const: auto
          type: string
        - description: names of fiber.studies.global_sensitivity.factors.NAMES
          items:
            type: string
          minItems: 2
          type: array
          uniqueItems: true
        default: auto
        description: auto (the leading n_factors of the screening), or a list of factor names
      n_factors:
        anyOf:
        - minimum: 2
          type: integer
        - type: 'null'
        description: default min(6, screened factors)
      seed:
        default: 1
        description: seed of the sample
        minimum: 0
        type: integer
    type: object
additionalProperties: false
description: Configuration of the Meyer et al. (2010) reproduction workflow.
properties:
  reduced:
    anyOf:
    - minLength: 1
      type: string
    - type: 'null'
    description: 'set by a configuration that cuts its study''s design (a smoke test''s mesh, fewer seeds,
      a subset of the runs): what it cuts. Every results page then says so under its title (fiber.studies.reduced);
      unset for a full configuration'
  targets:
    default:
    - reproduction
    description: what `snakemake` builds by default; the paper's reproduction unless set
    items:
      enum:
      - reproduction
      - global_sensitivity
      - scale
      - scale_large
      - eccentric
      type: string
    minItems: 1
    type: array
    uniqueItems: true
  integrator:
    description: integrator passed to fiber.simulate (fiber.numerics.solvers.INTEGRATORS)
    type: string
  model:
    anyOf:
    - additionalProperties: true
      type: object
    - type: 'null'
    description: overrides of fiber.Params fields (checked by fiber.Params.create)
  protocols:
    $ref: '#/$defs/Protocols'
  passive:
    $ref: '#/$defs/SeedsBlock'
  fixed_end:
    $ref: '#/$defs/SeedsBlock'
  desmin_study:
    $ref: '#/$defs/DesminBlock'
  sensitivity:
    $ref: '#/$defs/SensitivityBlock'
  length_tension:
    $ref: '#/$defs/LengthTensionBlock'
  mesh_check:
    $ref: '#/$defs/MeshCheckBlock'
  figures:
    $ref: '#/$defs/Figures'
  global_sensitivity:
    anyOf:
    - $ref: '#/$defs/GlobalBlock'
    - type: 'null'
  scale_study:
    anyOf:
    - $ref: '#/$defs/ScaleBlock'
    - type: 'null'
  eccentric_study:
    anyOf:
    - $ref: '#/$defs/EccentricBlock'
    - type: 'null'
required:
- integrator
- model
- protocols
- passive
- fixed_end
- desmin_study
- sensitivity
- length_tension
- mesh_check
- figures
type: object
