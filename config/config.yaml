# Science parameters of the full reproduction (threads, paths of outputs: see the profile).
# Every number in results/ traces to a rule and to one of these keys.
case: config/cases/paper_eq63.yaml          # the paper's case: Eq 62 with the Eq 63 tip inertias
validation_cases:                           # integrator validation runs on these (the first must be `case`)
  - config/cases/paper_eq63.yaml
  - config/cases/far_box.yaml

integrator:                                 # the numerical truth used by every later stage
  method: DOP853
  rtol: 1.0e-11
  atol: 1.0e-13

derivation:
  printed_eom_t_end: 120.0                  # s, run of the printed Eqs 7-11 for the drift evidence

sweep:                                      # Figs 3-4: the KBM map over the tip shape (Eq 61)
  k1: {min: -0.95, max: 0.95, n: 191}
  k2: {min: -0.95, max: 0.95, n: 191}
  shape_models: [box, ellipsoid, elliptic_cylinder, eq63_anchored]
  variants: [printed, derived, improved]
  mass: 20.0                                # kg, m2 of Eq 62
  density: 100.0                            # kg/m^3, rho of Eq 62
  cut_k2: {min: -0.95, max: 0.95, n: 1901}  # Fig 4: the line k1 = 0, finer than the map
  chunks: 8                                 # scatter jobs of the map

numerical_map:                              # where the closed form holds (full EOM on a coarser grid)
  k1: {min: -0.95, max: 0.95, n: 101}
  k2: {min: -0.95, max: 0.95, n: 101}
  shape_model: box                          # the tip of Eq 62 (20 kg, 100 kg/m^3): gamma crosses 1
  tau_end: 200.0
  dtau: 0.5
  trust: 1.0e-2                             # relative error below which the closed form is trusted
  record_points: []                         # e.g. [[0.0, -0.25]]: a .rrd per listed map point
  chunks: 8                                 # scatter jobs of the full-equation runs

validation:
  methods: [DOP853, Radau, LSODA]
  rtols: [1.0e-6, 1.0e-8, 1.0e-10]
  t_end: 30.0                               # s per validation run (tau ~ 500, ~80 precession cycles)
  dt: 0.05
  drift_bound: 1.0e-9                       # max relative drift of |H| and T + V at the tightest rtol
                                            # and at the `integrator` settings
  error_growth: 1.0                         # |run - reference| / amplitude <= error_growth * steps * rtol:
                                            # N local errors <= rtol add up; the flow does not amplify them
  truth_accuracy: 1.0e-8                    # max error / amplitude of the `integrator` settings: far below
                                            # the closed-form errors resolved (eps^2 ~ 6e-6 at eps 0.0025)

paper_case:                                 # Figs 5-8
  figure_tau_end: 60.0                      # figure span: ~10 precession and ~3 torsion periods
  long_tau_end: 2000.0
  dtau: 0.1

epsilon_study:                              # order of accuracy (barred quantities held fixed)
  epsilons: [0.02, 0.01, 0.005, 0.0025]
  tau_window: 100.0
  dtau: 0.1

recording:                                  # Rerun recordings (results/rerun/*.rrd)
  dtau: 0.5                                 # sample step of the long-window recordings (a multiple
                                            # of paper_case.dtau): ~6 MB per 2000-tau case
  connect: ""                               # or rerun+http://HOST:PORT/proxy: also stream there
pointing:
  boresight: [1.0, 0.0, 0.0]                # payload boresight in platform axes
  map_tau_end: 200.0                        # peak nutation over the (k1, k2) map, from the KBM series
  map_dtau: 0.25

peer:                                       # the same craft in Basilisk (extra `peer`)
  enabled: auto                             # auto: run when Basilisk is installed
  cases:                                    # free, damped (1 % torsion damping), spun up + damped
    - config/cases/paper_eq63.yaml
    - config/cases/far_box.yaml
    - config/cases/paper_damped.yaml
    - config/cases/spinup_paper.yaml
  t_end: 120.0                              # s per compared run
  sample: 0.5                               # s between compared samples
  method: RKF78                             # RK4 needs steps ~3e-4 s for 1e-8 rad/s: minutes
  ladder: [1.0e-9, 1.0e-10, 1.0e-11, 1.0e-12, 1.0e-13]   # RKF78 relative tolerances
  target: 1.0e-8                            # rad/s, agreement in the rates

figures:                                    # which map the paper's Figs 3-4 are drawn from
  shape_model: box                          # Eq 62's homogeneous tip: reproduces Fig 4's minimum
  variant: derived                          # the consistent KBM solution (Fig 4 overlays the others)

maneuver:                                   # beyond the paper: rotor torque and beam damping
  recording_points: 5000
  theta_deg: 0.3                            # rms nutation every maneuver starts from
  spin_up: {delta_h: 2000.0, torques: [2.0, 5.0, 20.0, 50.0], samples: 801}
  energy_sink:
    crafts: [config/cases/paper_eq63.yaml, config/cases/counter_spin.yaml]
    names: [paper, counter_spin]
    zetas: [0.0025, 0.005, 0.01]            # beam damping ratios
    spans: 1.0                              # run length in time constants
    samples: 1601
  resonance: {gammas: [1.3, 0.8], torques: [20.0, 50.0, 100.0, 200.0, 500.0, 1000.0, 2000.0], samples: 2001}

robust_design:                              # the robust design tool on each design spec
  specs: [config/designs/paper_craft.yaml, config/designs/small_platform.yaml]
  chunks: 4                                 # scatter chunks of each full-equation confirmation
  confirm_samples: 0                        # 0: each spec's own (default 1000)

design:                                     # the design tool on every validation case
  k1: {min: -0.95, max: 0.95, n: 39}        # closed-form search grid (step 0.05)
  k2: {min: -0.95, max: 0.95, n: 39}
  cut_n: 381                                # the line k1 = 0 (step 0.005)
  candidates: 3                             # minima per objective and search to confirm
  tau_end: 200.0                            # longest window a confirmation may integrate (its
                                            # own: 2 periods of the slowest beat)
  dtau: 0.5                                 # longest step it may take (its own: 32 per fastest period)
  variant: derived
