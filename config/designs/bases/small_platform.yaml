# A small platform with a fast rotor and a damped beam: the craft of the robust-design example
name: small_platform
spacecraft: {A: 450.0, C: 760.0, I_r: 160.0, K_y: 220.0, L: 1.3, c_y: 1.8}   # kg m^2, N m/rad, m, N m s/rad
tip:
  shape: {k1: 0.1, k2: -0.3, mass: 15.0, density: 300.0, model: box}        # kg, kg/m^3
initial: {omega: [0.06, 0.0, 0.2], omega_s: 40.0, alpha: 0.0, alpha_dot: 0.0}   # rad/s, rad, rad/s
epsilon: 0.01
