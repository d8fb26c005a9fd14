# A small damped craft whose nominal optimum (the fastest nutation decay, next to the
# torsion-precession resonance) fails the resonance margin once K_y is off by its tolerance:
# the robust design lies elsewhere, and the report shows both.
name: small_platform
base: bases/small_platform.yaml
variables:
  spacecraft.K_y: {min: 40.0, max: 400.0, n: 5, scale: log}     # N m/rad
  tip.shape.mass: {min: 8.0, max: 20.0, n: 3}                   # kg
  tip.shape.k2: {min: -0.6, max: 0.6, n: 3}
requirements:
  pointing: {max_deg: 0.26, initial_nutation_deg: 0.25}
  resonance_margin: {min: 0.15}
  decay_time: {max_s: 2500}
  tip_mass: {max_kg: 18}
tolerances:
  confidence: 0.9
  samples: 60
  seed: 11
  parameters:
    spacecraft.K_y: {kind: relative, value: 0.2}
    spacecraft.c_y: {kind: relative, value: 0.1}
    tip.Iy: {kind: relative, value: 0.05}
    initial.omega_s: {kind: relative, value: 0.03, distribution: normal}
objective: [decay_time]
