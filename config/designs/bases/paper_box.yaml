# Stabb & Schlack (1993): the parameters of Eq 62 with the tip of Eq 61 at (k1, k2) = (0, -0.25)
# as a homogeneous box of 20 kg at 100 kg/m^3 (Eq 62's mass and density), the physical tip
# that Eq 63 does not reproduce (results/derivation/tip_inertia.json).
name: paper_box
spacecraft: {A: 600.0, C: 1000.0, I_r: 200.0, K_y: 523.0, L: 1.5}   # kg m^2, N m/rad, m
tip:
  shape: {k1: 0.0, k2: -0.25, mass: 20.0, density: 100.0, model: box}
initial: {omega: [0.1, 0.0, 0.15], omega_s: 50.0, alpha: 0.1, alpha_dot: 0.0}   # rad/s, rad
epsilon: 0.01
rotor_torque: 0.0                  # N m
