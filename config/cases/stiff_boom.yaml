# A second craft beside the paper's: a larger platform and rotor, a heavier, denser tip on a
# stiffer beam. Its torsion is faster than the precession everywhere on the (k1, k2) square
# (gamma between 2.5 and 21, so no gamma = 1 resonance), unlike the paper's box tip.
name: stiff_boom
spacecraft: {A: 900.0, C: 1400.0, I_r: 300.0, K_y: 20000.0, L: 2.0}   # kg m^2, N m/rad, m
tip:
  shape: {k1: 0.2, k2: -0.4, mass: 30.0, density: 400.0, model: box}
initial: {omega: [0.08, 0.02, 0.2], omega_s: 40.0, alpha: 0.05, alpha_dot: 0.0}   # rad/s, rad
epsilon: 0.01
rotor_torque: 0.0                  # N m
