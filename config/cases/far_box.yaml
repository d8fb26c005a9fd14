# A case far from the paper's: a flat box tip (k1 = 0.5, k2 = 0.4) from its shape, larger
# transverse rates, the beam initially twisting, and a faster rotor.
name: far_box
spacecraft: {A: 600.0, C: 1000.0, I_r: 200.0, K_y: 523.0, L: 1.5}   # kg m^2, N m/rad, m
tip:
  shape: {k1: 0.5, k2: 0.4, mass: 20.0, density: 100.0, model: box}
initial: {omega: [0.05, -0.08, 0.3], omega_s: 80.0, alpha: 0.05, alpha_dot: 0.4}   # rad/s, rad
epsilon: 0.01
rotor_torque: 0.0                  # N m
