$schema: "https://json-schema.org/draft/2020-12/schema"
description: dualspin reproduction config (science parameters only)
type: object
additionalProperties: false
$defs:
  axis:
    type: object
    additionalProperties: false
    required: [min, max, n]
    properties:
      min: {type: number, exclusiveMinimum: -1, exclusiveMaximum: 1}
      max: {type: number, exclusiveMinimum: -1, exclusiveMaximum: 1}
      n: {type: integer, minimum: 1, description: number of grid points (>= 1)}
  method:
    type: string
    enum: [DOP853, RK45, Radau, LSODA, BDF]
  tol:
    type: number
    exclusiveMinimum: 0
    exclusiveMaximum: 1
  shape_model:
    type: string
    enum: [box, ellipsoid, elliptic_cylinder, eq63_anchored]
required: [case, validation_cases, integrator, derivation, sweep, numerical_map, validation,
           paper_case, epsilon_study, pointing, figures, recording]
properties:
  case: {type: string, pattern: "\\.ya?ml$"}
  validation_cases:
    type: array
    minItems: 1
    items: {type: string, pattern: "\\.ya?ml$"}
  integrator:
    type: object
    additionalProperties: false
    required: [method, rtol, atol]
    properties:
      method: {$ref: "#/$defs/method"}
      rtol: {$ref: "#/$defs/tol"}
      atol: {$ref: "#/$defs/tol"}
  derivation:
    type: object
    additionalProperties: false
    required: [printed_eom_t_end]
    properties:
      printed_eom_t_end: {type: number, exclusiveMinimum: 0}
  sweep:
    type: object
    additionalProperties: false
    required: [k1, k2, shape_models, variants, mass, density, cut_k2]
    properties:
      k1: {$ref: "#/$defs/axis"}
      k2: {$ref: "#/$defs/axis"}
      cut_k2: {$ref: "#/$defs/axis"}
      shape_models:
        type: array
        minItems: 1
        uniqueItems: true
        items: {$ref: "#/$defs/shape_model"}
      variants:
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: string, enum: [printed, derived, improved]}
      mass: {type: number, exclusiveMinimum: 0}
      density: {type: number, exclusiveMinimum: 0}
  numerical_map:
    type: object
    additionalProperties: false
    required: [k1, k2, shape_model, tau_end, dtau]
    properties:
      k1: {$ref: "#/$defs/axis"}
      k2: {$ref: "#/$defs/axis"}
      shape_model: {$ref: "#/$defs/shape_model"}
      tau_end: {type: number, exclusiveMinimum: 0}
      dtau: {type: number, exclusiveMinimum: 0}
      record_points:
        description: (k1, k2) points of the map that also get a Rerun recording (off when empty)
        type: array
        default: []
        items:
          type: array
          minItems: 2
          maxItems: 2
          items: {type: number, exclusiveMinimum: -1, exclusiveMaximum: 1}
  validation:
    type: object
    additionalProperties: false
    required: [methods, rtols, t_end, dt, drift_bound, agreement_factor]
    properties:
      methods: {type: array, minItems: 1, uniqueItems: true, items: {$ref: "#/$defs/method"}}
      rtols: {type: array, minItems: 2, items: {$ref: "#/$defs/tol"}}
      t_end: {type: number, exclusiveMinimum: 0}
      dt: {type: number, exclusiveMinimum: 0}
      drift_bound: {$ref: "#/$defs/tol"}
      agreement_factor: {type: number, minimum: 1}
  paper_case:
    type: object
    additionalProperties: false
    required: [figure_tau_end, long_tau_end, dtau]
    properties:
      figure_tau_end: {type: number, exclusiveMinimum: 0}
      long_tau_end: {type: number, exclusiveMinimum: 0}
      dtau: {type: number, exclusiveMinimum: 0}
  epsilon_study:
    type: object
    additionalProperties: false
    required: [epsilons, tau_window, dtau]
    properties:
      epsilons:
        type: array
        minItems: 2
        items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.2}
      tau_window: {type: number, exclusiveMinimum: 0}
      dtau: {type: number, exclusiveMinimum: 0}
  pointing:
    type: object
    additionalProperties: false
    required: [boresight, map_tau_end, map_dtau]
    properties:
      boresight: {type: array, minItems: 3, maxItems: 3, items: {type: number}}
      map_tau_end: {type: number, exclusiveMinimum: 0}
      map_dtau: {type: number, exclusiveMinimum: 0}
  recording:
    type: object
    additionalProperties: false
    required: [dtau]
    properties:
      dtau: {type: number, exclusiveMinimum: 0}
  peer:
    type: object
    additionalProperties: false
    description: >-
      The same craft in Basilisk (optional extra `peer`), compared with the full equations.
    default: {}
    properties:
      enabled:
        description: run the peer check (auto = when Basilisk is installed)
        enum: [auto, true, false]
        default: auto
      t_end: {type: number, exclusiveMinimum: 0, default: 120.0,
              description: "s, length of each compared run"}
      sample: {type: number, exclusiveMinimum: 0, default: 0.5,
               description: "s, spacing of the compared samples"}
      method:
        description: >-
          Basilisk integrator: RKF78 (adaptive, ladder of relative tolerances) or RK4 (fixed
          step, ladder of steps in s)
        enum: [RK4, RKF78]
        default: RKF78
      ladder:
        description: >-
          Basilisk settings from coarse to fine; refinement stops when two successive runs
          differ by less than `target` in every rate
        type: array
        minItems: 2
        items: {type: number, exclusiveMinimum: 0}
        default: [1.0e-9, 1.0e-10, 1.0e-11, 1.0e-12, 1.0e-13]
      target: {type: number, exclusiveMinimum: 0, default: 1.0e-8,
               description: "rad/s, agreement target in the rates"}
  figures:
    type: object
    additionalProperties: false
    required: [shape_model, variant]
    properties:
      shape_model: {$ref: "#/$defs/shape_model"}
      variant: {type: string, enum: [printed, derived, improved]}
