# The paper's craft (Eq 62, tip of Eq 61 as a 20 kg box): beam stiffness, damping ratio, tip
# mass and shape chosen for a pointing budget, a resonance margin and a nutation decay time,
# still met with 90 % probability (stated with 95 % confidence) under the tolerances.
name: paper_craft
base: bases/paper_box.yaml
variables:
  spacecraft.K_y: {min: 200.0, max: 1200.0, n: 5, scale: log}   # N m/rad
  spacecraft.zeta: {min: 0.02, max: 0.08, n: 3}                 # damping ratio of the torsion mode
  tip.shape.mass: {min: 10.0, max: 30.0, n: 3}                  # kg
  tip.shape.k2: {min: -0.6, max: 0.6, n: 5}
requirements:
  pointing: {max_deg: 0.30, initial_nutation_deg: 0.25, boresight: [1.0, 0.0, 0.0]}
  resonance_margin: {min: 0.2}
  decay_time: {max_s: 3000}
  tip_mass: {max_kg: 25}
tolerances:
  confidence: 0.9
  statement_confidence: 0.95
  samples: 60
  seed: 1993
  parameters:
    spacecraft.K_y: {kind: relative, value: 0.1}
    spacecraft.c_y: {kind: relative, value: 0.2}
    tip.Iy: {kind: relative, value: 0.05}
    spacecraft.A: {kind: relative, value: 0.02}
    spacecraft.C: {kind: relative, value: 0.02}
    initial.omega_s: {kind: relative, value: 0.02, distribution: normal}
objective: [decay_time, pointing]
