# a craft none of the project's cases or specs use: a small platform, a fast rotor
name: unseen_base
spacecraft: {A: 420.0, C: 700.0, I_r: 150.0, K_y: 200.0, L: 1.2, c_y: 1.5}
tip:
  shape: {k1: 0.1, k2: -0.3, mass: 15.0, density: 300.0, model: box}
initial: {omega: [0.06, 0.0, 0.2], omega_s: 40.0, alpha: 0.0, alpha_dot: 0.0}
epsilon: 0.01
