# Tiny preset for CI and pytest (merged over config/config.yaml with --configfile).
validation_cases:
  - config/cases/paper_eq63.yaml
  - config/cases/far_box.yaml
derivation:
  printed_eom_t_end: 20.0
sweep:
  k1: {min: -0.9, max: 0.9, n: 7}
  k2: {min: -0.9, max: 0.9, n: 7}
  shape_models: [box, eq63_anchored]
  variants: [printed, derived, improved]
  mass: 20.0
  density: 100.0
  cut_k2: {min: -0.9, max: 0.9, n: 181}
  chunks: 3                                 # the SLURM test gathers 2: the table must not change
numerical_map:
  k1: {min: -0.6, max: 0.6, n: 3}
  k2: {min: -0.6, max: 0.6, n: 3}
  shape_model: box
  tau_end: 40.0
  dtau: 0.5
  trust: 1.0e-2                             # relative error below which the closed form is trusted
  record_points: [[0.0, -0.25]]
  chunks: 2
validation:
  methods: [DOP853, LSODA]
  rtols: [1.0e-6, 1.0e-8]
  t_end: 5.0
  dt: 0.05
  drift_bound: 1.0e-7
  error_growth: 1.0
  truth_accuracy: 1.0e-8
paper_case:
  figure_tau_end: 40.0
  long_tau_end: 100.0
  dtau: 0.5
epsilon_study:
  epsilons: [0.02, 0.01]
  tau_window: 20.0
  dtau: 0.5
recording:
  dtau: 0.5
pointing:
  boresight: [1.0, 0.0, 0.0]
  map_tau_end: 40.0
  map_dtau: 0.5
peer:
  cases:                                    # free, and spun up + damped
    - config/cases/paper_eq63.yaml
    - config/cases/spinup_paper.yaml
  t_end: 10.0
  sample: 0.5
  method: RK4
  ladder: [0.01, 0.005, 0.0025, 0.00125]
  target: 1.0e-4
maneuver:
  recording_points: 200
  theta_deg: 0.3
  spin_up: {delta_h: 500.0, torques: [20.0, 50.0], samples: 101}
  energy_sink:
    crafts: [config/cases/paper_eq63.yaml, config/cases/counter_spin.yaml]
    names: [paper, counter_spin]
    zetas: [0.01]
    spans: 0.2
    samples: 201
  resonance: {gammas: [1.3, 0.8], torques: [100.0, 2000.0], samples: 501}
robust_design:
  specs: [config/designs/small_platform.yaml]
  chunks: 2
  confirm_samples: 100
design:
  k1: {min: -0.9, max: 0.9, n: 7}
  k2: {min: -0.9, max: 0.9, n: 7}
  cut_n: 37
  candidates: 1
  tau_end: 20.0
  dtau: 0.5
  variant: derived
