$schema: "https://json-schema.org/draft/2020-12/schema"
description: >-
  A design spec for `dualspin design SPEC.yaml`: a base craft, the design variables and
  their bounds, the requirements every design must meet, the tolerances they must be met
  under (at a confidence level), and the objective to minimise among the feasible designs.
type: object
additionalProperties: false
required: [base, variables, requirements, tolerances, objective]
$defs:
  variable:
    type: object
    additionalProperties: false
    required: [min, max]
    properties:
      min:
        description: lower bound of the variable (SI units of the case key)
        type: number
      max:
        description: upper bound of the variable (> min)
        type: number
      n:
        description: >-
          number of grid values from min to max (>= 2); give n or step, not both
          (default 9)
        type: integer
        minimum: 2
        maximum: 401
      step:
        description: >-
          grid step from min (linear scale only); the last value is the largest
          min + k step <= max
        type: number
        exclusiveMinimum: 0
      scale:
        description: spacing of the grid values (log needs min > 0)
        type: string
        enum: [linear, log]
  tolerance:
    type: object
    additionalProperties: false
    required: [kind, value]
    properties:
      kind:
        description: >-
          relative (the parameter times 1 + d) or absolute (the parameter plus d, in its SI
          unit)
        type: string
        enum: [relative, absolute]
      value:
        description: >-
          size of d: the half-width of a uniform distribution, or the standard deviation
          of a normal one
        type: number
        minimum: 0
      distribution:
        description: distribution of d (default uniform)
        type: string
        enum: [uniform, normal]
  limit_max:
    type: object
    additionalProperties: false
    required: [max]
    properties:
      max:
        description: the largest value allowed at the confidence level
        type: number
        exclusiveMinimum: 0
properties:
  name:
    description: name of the design (default the spec file's stem); names the outputs
    type: string
    pattern: "^[A-Za-z0-9_.-]+$"
  base:
    description: >-
      case file of the craft (platform, rotor, beam, tip, initial state); a relative path is
      read relative to the spec file. Variables replace its values.
    type: string
    pattern: "\\.ya?ml$"
  method:
    description: >-
      robust (default): grid search with requirements under tolerances;
      local_minima: the local minima of the paper's measure and of the peak nutation
      over tip.shape.k1 x tip.shape.k2 (the variables must be exactly those two), without
      requirements or tolerances (give them empty)
    type: string
    enum: [robust, local_minima]
  variant:
    description: >-
      KBM variant of the search (default improved: the exact linearised phase rates keep it
      within ~1 % of the full equations over tau <= 2000 on the validated cases, where the
      first-order rates drift by 5 % by tau = 60)
    type: string
    enum: [printed, derived, improved]
  variables:
    description: >-
      the design variables, each with its bounds and grid; the candidates are the full
      grid over all of them (at most 200000)
    type: object
    additionalProperties: false
    minProperties: 1
    properties:
      spacecraft.K_y: {$ref: "#/$defs/variable", description: "beam torsional stiffness [N m/rad]"}
      spacecraft.c_y: {$ref: "#/$defs/variable", description: "beam torsional damping [N m s/rad]"}
      spacecraft.zeta:
        $ref: "#/$defs/variable"
        description: >-
          damping ratio of the bare torsion mode (c_y = 2 zeta sqrt(K_y Iy)); not with
          spacecraft.c_y
      tip.shape.k1: {$ref: "#/$defs/variable", description: "tip shape k1 of Eq 61 (|k1| < 1)"}
      tip.shape.k2: {$ref: "#/$defs/variable", description: "tip shape k2 of Eq 61 (|k2| < 1)"}
      tip.shape.mass: {$ref: "#/$defs/variable", description: "tip mass [kg]"}
      tip.shape.density: {$ref: "#/$defs/variable", description: "tip density [kg/m^3]"}
  requirements:
    description: >-
      what every design must meet at the confidence level over the tolerance samples;
      masked designs (closed form singular or near-singular, tip or hub not realisable)
      fail every requirement
    type: object
    additionalProperties: false
    properties:
      pointing:
        description: >-
          pointing error of a platform-fixed boresight (cone-angle error, degrees), its peak
          over all time (the closed form's phase torus; the full equations over whole beat
          periods)
        type: object
        additionalProperties: false
        required: [max_deg]
        properties:
          max_deg:
            description: largest peak pointing error allowed [deg]
            type: number
            exclusiveMinimum: 0
          boresight:
            description: boresight direction in platform axes (default [1, 0, 0])
            type: array
            minItems: 3
            maxItems: 3
            items: {type: number}
          initial_nutation_deg:
            description: >-
              the stated initial disturbance: the craft starts rigidly nutating at this
              angle (omega_y = alpha = alpha_dot = 0, omega_z and omega_s of the case);
              default: the case's own initial rates
            type: number
            exclusiveMinimum: 0
            maximum: 10
          beats:
            description: >-
              whole beat periods 2 pi / |nu_torsion - nu_precession| of the full-equation
              window (default 4; the window is at least min_tau)
            type: integer
            minimum: 1
            maximum: 50
          min_tau:
            description: shortest full-equation window in tau (default 400)
            type: number
            exclusiveMinimum: 0
            maximum: 5000
      rms_wx:
        $ref: "#/$defs/limit_max"
        description: the paper's measure (RMS of the Omega_x coefficients of Eq 38)
      resonance_margin:
        description: >-
          distance from the torsion-precession resonances, min(|gamma - 1|, |3 gamma - 1|)
        type: object
        additionalProperties: false
        required: [min]
        properties:
          min:
            description: the smallest margin allowed at the confidence level
            type: number
            exclusiveMinimum: 0
      decay_time:
        description: >-
          time constant of the nutation angle's decay by the beam damping (energy sink),
          -1 / Re(lambda) of the nutation mode of the damped linearised motion
          (dualspin.analysis.slowflow); a growing or undamped nutation fails
        type: object
        additionalProperties: false
        required: [max_s]
        properties:
          max_s:
            description: largest time constant allowed [s]
            type: number
            exclusiveMinimum: 0
      realisable:
        description: >-
          physical realisability beyond the tip's own (always required: positive inertias
          meeting the triangle inequalities, Ix, Iy < A, Iz < C)
        type: object
        additionalProperties: false
        required: [hub]
        properties:
          hub:
            description: >-
              also require the rest of the craft, diag(A - Ix, A - Iy, C + I_r - Iz), to
              meet the triangle inequalities (the paper's craft is a flat disc at the limit,
              C + I_r = 2 A, and fails it by 0.2 %)
            type: boolean
      tip_mass:
        description: tip mass budget
        type: object
        additionalProperties: false
        required: [max_kg]
        properties:
          max_kg:
            description: largest tip mass allowed [kg]
            type: number
            exclusiveMinimum: 0
  tolerances:
    description: >-
      the uncertainty every design must withstand: N samples of the listed parameters
      (independent), drawn from a seeded stream; the confirmation draws its own, independent
      samples
    type: object
    additionalProperties: false
    required: [confidence, samples, seed]
    properties:
      confidence:
        description: >-
          fraction p of the tolerance population that must meet every requirement (e.g.
          0.99): each requirement is judged at its p-quantile
        type: number
        exclusiveMinimum: 0.5
        exclusiveMaximum: 1
      statement_confidence:
        description: >-
          confidence c with which the p-quantile is stated (default 0.95): the search uses
          the order statistic that bounds the quantile with confidence c, which needs at
          least ln(1 - c) / ln(p) samples (299 for p = 0.99)
        type: number
        exclusiveMinimum: 0.5
        exclusiveMaximum: 1
      samples:
        description: tolerance samples per candidate in the search
        type: integer
        minimum: 1
        maximum: 100000
      confirm_samples:
        description: >-
          independent tolerance samples of the full-equation confirmation (default 1000,
          at least 1000)
        type: integer
        minimum: 1000
        maximum: 100000
      seed:
        description: seed of the sample streams (the search and the confirmation use two
          independent streams spawned from it)
        type: integer
        minimum: 0
      parameters:
        description: the uncertain parameters (any of the keys below), each a tolerance
        type: object
        additionalProperties: false
        properties:
          spacecraft.A: {$ref: "#/$defs/tolerance", description: "platform transverse inertia A"}
          spacecraft.C: {$ref: "#/$defs/tolerance", description: "platform axial inertia C"}
          spacecraft.I_r: {$ref: "#/$defs/tolerance", description: "rotor axial inertia I_r"}
          spacecraft.K_y: {$ref: "#/$defs/tolerance", description: "beam stiffness K_y"}
          spacecraft.c_y: {$ref: "#/$defs/tolerance", description: "beam damping c_y"}
          tip.Ix: {$ref: "#/$defs/tolerance", description: "tip inertia Ix (after the shape)"}
          tip.Iy: {$ref: "#/$defs/tolerance", description: "tip inertia Iy (after the shape)"}
          tip.Iz: {$ref: "#/$defs/tolerance", description: "tip inertia Iz (after the shape)"}
          tip.shape.k1: {$ref: "#/$defs/tolerance", description: "tip shape k1"}
          tip.shape.k2: {$ref: "#/$defs/tolerance", description: "tip shape k2"}
          tip.shape.mass: {$ref: "#/$defs/tolerance", description: "tip mass"}
          initial.omega_x: {$ref: "#/$defs/tolerance", description: "initial omega_x"}
          initial.omega_y: {$ref: "#/$defs/tolerance", description: "initial omega_y"}
          initial.omega_z: {$ref: "#/$defs/tolerance", description: "initial omega_z"}
          initial.omega_s: {$ref: "#/$defs/tolerance", description: "initial rotor rate omega_s"}
  objective:
    description: >-
      one requirement name to minimise among the feasible designs (its quantile; for
      resonance_margin the margin is maximised), or a list of two for a Pareto front; a
      requirement named here need not be limited in requirements (then it is only
      measured)
    type: array
    minItems: 1
    maxItems: 2
    items:
      type: string
      enum: [pointing, rms_wx, resonance_margin, decay_time, tip_mass]
  search:
    description: settings of method local_minima (the tip-shape search)
    type: object
    additionalProperties: false
    properties:
      cut_n: {type: integer, minimum: 3, description: "samples of the line k1 = 0"}
      candidates:
        type: integer
        minimum: 1
        maximum: 20
        description: minima per objective and search confirmed with the full equations
      tau_end: {type: number, exclusiveMinimum: 0, description: "tau window of both objectives"}
      dtau: {type: number, exclusiveMinimum: 0, description: "sample step of that window"}
