# K_y, tip mass and tip shape as variables; pointing, resonance margin and decay time
base: unseen_base.yaml
variables:
  spacecraft.K_y: {min: 40.0, max: 400.0, n: 4, scale: log}
  tip.shape.mass: {min: 8.0, max: 20.0, n: 3}
  tip.shape.k2: {min: -0.6, max: 0.6, n: 3}
requirements:
  pointing: {max_deg: 0.26, initial_nutation_deg: 0.25, min_tau: 200}
  resonance_margin: {min: 0.25}
  decay_time: {max_s: 2500}
  tip_mass: {max_kg: 18}
tolerances:
  confidence: 0.9
  samples: 40
  seed: 7
  parameters:
    spacecraft.K_y: {kind: relative, value: 0.08}
    spacecraft.c_y: {kind: relative, value: 0.1}
    tip.Iy: {kind: relative, value: 0.05}
    initial.omega_s: {kind: relative, value: 0.03, distribution: normal}
objective: [decay_time]
