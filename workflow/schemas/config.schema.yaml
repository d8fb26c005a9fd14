$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  dualspin reproduction config (science parameters only; threads, memory and runtime are
  declared by the rules, executors by the profiles). config/config.yaml is the full run,
  config/test.yaml the tiny run merged over it by the tests and CI.
type: object
additionalProperties: false
$defs:
  axis:
    type: object
    additionalProperties: false
    required: [min, max, n]
    properties:
      min:
        description: first grid value (a shape parameter, strictly between -1 and 1)
        type: number
        exclusiveMinimum: -1
        exclusiveMaximum: 1
      max:
        description: last grid value (> min when n > 1, strictly between -1 and 1)
        type: number
        exclusiveMinimum: -1
        exclusiveMaximum: 1
      n:
        description: number of evenly spaced grid points from min to max (>= 1)
        type: integer
        minimum: 1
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
           paper_case, epsilon_study, pointing, figures, recording, maneuver, design]
properties:
  case:
    description: >-
      case file (config/cases/*.yaml) of the spacecraft every stage runs on; the paper's is
      Eq 62 with the Eq 63 tip inertias
    type: string
    pattern: "\\.ya?ml$"
  validation_cases:
    description: >-
      case files of the integrator validation and of the long-window comparisons and
      recordings; the first entry must be `case`
    type: array
    minItems: 1
    items: {type: string, pattern: "\\.ya?ml$"}
  integrator:
    description: the integration of the full equations (Eqs 7-11) used by every later stage
    type: object
    additionalProperties: false
    required: [method, rtol, atol]
    properties:
      method:
        description: scipy solve_ivp method
        $ref: "#/$defs/method"
      rtol:
        description: relative tolerance
        $ref: "#/$defs/tol"
      atol:
        description: absolute tolerance
        $ref: "#/$defs/tol"
  derivation:
    description: the symbolic audit of the printed equations against the re-derived ones
    type: object
    additionalProperties: false
    required: [printed_eom_t_end]
    properties:
      printed_eom_t_end:
        description: >-
          length in seconds of the runs of the printed and the derived Eqs 7-11 whose
          invariant drift is the evidence for the printed equations' misprints
        type: number
        exclusiveMinimum: 0
  sweep:
    description: Figs 3-4, the closed-form (KBM) perturbation map over the tip shape (Eq 61)
    type: object
    additionalProperties: false
    required: [k1, k2, shape_models, variants, mass, density, cut_k2, chunks]
    properties:
      chunks:
        description: scatter chunks of the map (one job each, gathered into kbm_map.parquet)
        type: integer
        minimum: 1
      k1:
        description: grid of the tip shape parameter k1 of Eq 61
        $ref: "#/$defs/axis"
      k2:
        description: grid of the tip shape parameter k2 of Eq 61
        $ref: "#/$defs/axis"
      cut_k2:
        description: grid of k2 on the line k1 = 0 (Fig 4), finer than the map
        $ref: "#/$defs/axis"
      shape_models:
        description: tip bodies that turn (k1, k2) into tip inertias; one map per model
        type: array
        minItems: 1
        uniqueItems: true
        items: {$ref: "#/$defs/shape_model"}
      variants:
        description: >-
          closed-form solutions mapped: the paper's printed KBM, the re-derived one, and the
          improved one
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: string, enum: [printed, derived, improved]}
      mass:
        description: tip mass m2 in kg (Eq 62)
        type: number
        exclusiveMinimum: 0
      density:
        description: tip density rho in kg/m^3 (Eq 62)
        type: number
        exclusiveMinimum: 0
  numerical_map:
    description: >-
      where the closed form holds: the full equations integrated on a coarser (k1, k2) grid
      and compared with every closed-form variant
    type: object
    additionalProperties: false
    required: [k1, k2, shape_model, tau_end, dtau, chunks]
    properties:
      chunks:
        description: >-
          scatter chunks of the full-equation runs (one job each, gathered into
          numerical_map.parquet)
        type: integer
        minimum: 1
      k1:
        description: grid of k1 (one full-equation run per grid point)
        $ref: "#/$defs/axis"
      k2:
        description: grid of k2
        $ref: "#/$defs/axis"
      shape_model:
        description: tip body of the map (must be one of sweep.shape_models)
        $ref: "#/$defs/shape_model"
      tau_end:
        description: nondimensional time span of each run (tau of Eq 14)
        type: number
        exclusiveMinimum: 0
      dtau:
        description: sample step in tau at which runs and closed forms are compared
        type: number
        exclusiveMinimum: 0
      trust:
        description: >-
          trust level of the closed form: a relative error of omega_x_bar against the full
          equations below it counts as trusted (the validity map's contour; the pointing
          claim decides only where the map is below it)
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 1.0e-2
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
    description: >-
      integrator validation: each method at each rtol, and the `integrator` settings through
      solve_ivp and the batch path, against a 100x tighter DOP853 reference, and the drift of
      |H| and T + V; a failed check stops the pipeline
    type: object
    additionalProperties: false
    required: [methods, rtols, t_end, dt, drift_bound, error_growth, truth_accuracy]
    properties:
      methods:
        description: scipy solve_ivp methods validated
        type: array
        minItems: 1
        uniqueItems: true
        items: {$ref: "#/$defs/method"}
      rtols:
        description: relative tolerances each method runs at (at least two, for convergence)
        type: array
        minItems: 2
        items: {$ref: "#/$defs/tol"}
      t_end:
        description: length in seconds of each validation run
        type: number
        exclusiveMinimum: 0
      dt:
        description: sample step in seconds at which runs are compared with the reference
        type: number
        exclusiveMinimum: 0
      drift_bound:
        description: >-
          largest relative drift of |H| and T + V allowed at the tightest rtol and at the
          `integrator` settings
        $ref: "#/$defs/tol"
      error_growth:
        description: >-
          a run passes if |run - reference| / amplitude <= error_growth * steps * rtol: the
          local errors (each <= rtol) of its accepted steps add up; the factor bounds how much
          the flow amplifies them over the window (1: carried without growth)
        type: number
        exclusiveMinimum: 0
      truth_accuracy:
        description: >-
          largest error / amplitude allowed for the `integrator` settings against the 100x
          tighter reference: the numerical truth must resolve the closed-form errors
        type: number
        exclusiveMinimum: 0
  paper_case:
    description: Figs 5-8, the closed form against the full equations for the validation cases
    type: object
    additionalProperties: false
    required: [figure_tau_end, long_tau_end, dtau]
    properties:
      figure_tau_end:
        description: tau span of Figs 5-8
        type: number
        exclusiveMinimum: 0
      long_tau_end:
        description: tau span of the long window (fit metrics, phase drift, recordings)
        type: number
        exclusiveMinimum: 0
      dtau:
        description: sample step in tau of both windows
        type: number
        exclusiveMinimum: 0
  epsilon_study:
    description: >-
      order of accuracy of the closed form: its error against the full equations as epsilon
      shrinks with the barred quantities held fixed
    type: object
    additionalProperties: false
    required: [epsilons, tau_window, dtau]
    properties:
      epsilons:
        description: small parameters epsilon of Eq 14 run (at least two, below 0.2)
        type: array
        minItems: 2
        items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.2}
      tau_window:
        description: tau span over which each error is measured
        type: number
        exclusiveMinimum: 0
      dtau:
        description: sample step in tau of the error measurement
        type: number
        exclusiveMinimum: 0
  pointing:
    description: pointing accuracy beyond the paper (nutation of a payload boresight)
    type: object
    additionalProperties: false
    required: [boresight, map_tau_end, map_dtau]
    properties:
      boresight:
        description: payload boresight direction in platform axes (x, y, z)
        type: array
        minItems: 3
        maxItems: 3
        items: {type: number}
      map_tau_end:
        description: tau span over which the peak nutation of each map point is taken
        type: number
        exclusiveMinimum: 0
      map_dtau:
        description: sample step in tau of the peak nutation map
        type: number
        exclusiveMinimum: 0
  recording:
    description: Rerun recordings of the validation cases on the long window
    type: object
    additionalProperties: false
    required: [dtau]
    properties:
      dtau:
        description: sample step in tau of the recordings (a whole multiple of paper_case.dtau)
        type: number
        exclusiveMinimum: 0
      connect:
        description: >-
          gRPC URL of a running Rerun viewer or server (rerun+http://HOST:PORT/proxy) that
          the recording rules also stream to while they write; empty: files only
        type: string
        pattern: "^$|^rerun\\+https?://[^/ ]+/proxy$"
        default: ""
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
      cases:
        description: case files built in Basilisk and compared (free, damped, torqued)
        type: array
        minItems: 1
        items: {type: string, pattern: "\\.ya?ml$"}
        default: [config/cases/paper_eq63.yaml, config/cases/far_box.yaml]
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
  robust_design:
    description: >-
      The robust design tool on design specs: each spec's closed-form search over its
      variables and tolerance samples, then the confirmation of the chosen designs with the
      full equations in scatter chunks, gathered into results/robust/{spec}/design.json.
    type: object
    additionalProperties: false
    required: [specs, chunks]
    properties:
      specs:
        description: design spec files (YAML; see docs/reference/design_spec), one design each
        type: array
        minItems: 0
        items: {type: string}
      chunks:
        description: scatter chunks of each spec's full-equation confirmation (one job each)
        type: integer
        minimum: 1
        maximum: 64
      confirm_samples:
        description: >-
          tolerance samples of the confirmation, replacing each spec's own
          (tolerances.confirm_samples, default 1000) when positive; 0 keeps the spec's own.
          The test preset uses fewer
        type: integer
        minimum: 0
  design:
    description: >-
      The design tool run on every validation case: local minima of the closed-form
      perturbation and peak nutation over the tip shape, confirmed with the full equations.
      Cases given by tip inertias use sweep.mass, sweep.density and figures.shape_model.
    type: object
    additionalProperties: false
    required: [k1, k2, cut_n, candidates, tau_end, dtau, variant]
    properties:
      k1: {$ref: "#/$defs/axis", description: closed-form search grid along k1}
      k2: {$ref: "#/$defs/axis", description: closed-form search grid along k2}
      cut_n:
        description: samples of the line k1 = 0 searched for its own minima (Fig 4's line)
        type: integer
        minimum: 3
      candidates:
        description: >-
          minima per objective and per search (grid, k1 = 0), best first, confirmed with
          the full equations (25 runs each on the grid, 5 on the line)
        type: integer
        minimum: 1
        maximum: 20
      tau_end:
        description: >-
          longest tau window a full-equation confirmation may integrate: its window is two
          periods of the slowest beat of the candidate's frequencies (a longer one leaves the
          candidate inconclusive); the objectives themselves need no window
        type: number
        exclusiveMinimum: 0
      dtau:
        description: longest sample step of a confirmation (its own resolves the fastest harmonic)
        type: number
        exclusiveMinimum: 0
      variant:
        description: KBM variant searched
        type: string
        enum: [printed, derived, improved]
  figures:
    description: which map the paper's Figs 3-4 are drawn from
    type: object
    additionalProperties: false
    required: [shape_model, variant]
    properties:
      shape_model:
        description: tip body of Figs 3-4 (must be one of sweep.shape_models)
        $ref: "#/$defs/shape_model"
      variant:
        description: closed-form solution drawn in Fig 3 (Fig 4 overlays the others)
        type: string
        enum: [printed, derived, improved]
  maneuver:
    description: >-
      maneuvers beyond the paper (rotor torque T~ of Eq 10 not zero, beam damping c_y):
      spin-up, energy sink, passage through gamma = 1; every run starts on the nutation mode
    type: object
    additionalProperties: false
    required: [theta_deg, spin_up, energy_sink, resonance, recording_points]
    properties:
      recording_points:
        description: most samples per run in the maneuver recordings (longer runs decimated)
        type: integer
        minimum: 2
      theta_deg:
        description: deg, rms nutation angle every maneuver starts from
        type: number
        exclusiveMinimum: 0
        maximum: 5
      coast:
        description: >-
          the coast window the final nutation of a spin-up or a passage is measured over,
          sized from the two modes' frequencies at the final steady spin
        type: object
        additionalProperties: false
        default: {beats: 2, samples_per_period: 32}
        properties:
          beats: {type: integer, minimum: 1, default: 2,
                  description: "whole periods of the slowest frequency of the nutation angle"}
          samples_per_period: {type: integer, minimum: 8, default: 32,
                               description: "samples per period of its fastest frequency (also the energy sink's fitted samples)"}
      spin_up:
        description: spin-ups of `case` adding delta_h to the rotor at each torque, no damping
        type: object
        additionalProperties: false
        required: [delta_h, torques, samples]
        properties:
          delta_h: {type: number, exclusiveMinimum: 0,
                    description: "N m s, rotor axial momentum added by each spin-up"}
          torques:
            description: N m, rotor torques (at least two, to see the error fall with torque)
            type: array
            minItems: 2
            items: {type: number, exclusiveMinimum: 0}
          samples: {type: integer, minimum: 11,
                    description: "output samples of each run's torque phase (the coast has its own)"}
      energy_sink:
        description: >-
          free damped crafts; the decaying and the growing craft are named by `names`
          (one per file of `crafts`)
        type: object
        additionalProperties: false
        required: [crafts, names, zetas, spans, samples]
        properties:
          crafts:
            description: case files of the crafts (their own torque and damping are replaced)
            type: array
            minItems: 2
            items: {type: string, pattern: "\\.ya?ml$"}
          names:
            description: one label per craft file
            type: array
            minItems: 2
            items: {type: string}
          zetas:
            description: damping ratios c_y / (2 sqrt(K_y Iy)) of the beam
            type: array
            minItems: 1
            items: {type: number, exclusiveMinimum: 0, maximum: 0.2}
          spans: {type: number, exclusiveMinimum: 0,
                  description: "least run length in averaged time constants of the nutation energy (the run spans whole periods of the slowest frequency of the nutation angle; its rate is fitted at `coast.samples_per_period` samples per period of the fastest)"}
          samples: {type: integer, minimum: 11, description: "output samples per run (the figure's series)"}
      resonance:
        description: spin-ups of `case` through gamma = 1 (gamma of Eq 14 falls as h_a grows)
        type: object
        additionalProperties: false
        required: [gammas, torques, samples]
        properties:
          gammas:
            description: gamma at the start (> 1) and at the end (< 1) of the spin-up
            type: array
            minItems: 2
            maxItems: 2
            items: {type: number, exclusiveMinimum: 0}
          torques:
            description: N m, rotor torques (the sweep rate d omega_z'/dt is T~/A)
            type: array
            minItems: 1
            items: {type: number, exclusiveMinimum: 0}
          samples: {type: integer, minimum: 11,
                    description: "output samples of each run's torque phase (the coast has its own)"}
