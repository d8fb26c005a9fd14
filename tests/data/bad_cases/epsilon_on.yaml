# Stabb & Schlack (1993): the parameters of Eq 62 with the tip inertias of Eq 63
# (the local minimum of Fig 4, k1 = 0, k2 = -0.25).
name: paper_eq63
spacecraft: {A: 600.0, C: 1000.0, I_r: 200.0, K_y: 523.0, L: 1.5}   # kg m^2, kg m^2, kg m^2, N m/rad, m
tip:
  inertia: [26.5, 21.2, 21.2]      # Ix, Iy, Iz about the tip's centre of mass, kg m^2
initial: {omega: [0.1, 0.0, 0.15], omega_s: 50.0, alpha: 0.1, alpha_dot: 0.0}   # rad/s, rad/s, rad, rad/s
epsilon: on
rotor_torque: 0.0                  # N m, the T~ of Eq 10
