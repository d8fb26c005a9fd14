# The paper's craft (Eq 62 with the tip of Eq 63) with a damped beam: c_y = 2.1 N m s/rad is
# a damping ratio c_y / (2 sqrt(K_y I_y)) of 1 % for the tip's torsion mode.
name: paper_damped
spacecraft: {A: 600.0, C: 1000.0, I_r: 200.0, K_y: 523.0, L: 1.5, c_y: 2.1}   # kg m^2, N m/rad, m, N m s/rad
tip:
  inertia: [26.5, 21.2, 21.2]      # Ix, Iy, Iz about the tip's centre of mass, kg m^2
initial: {omega: [0.1, 0.0, 0.15], omega_s: 50.0, alpha: 0.1, alpha_dot: 0.0}   # rad/s, rad/s, rad, rad/s
epsilon: 0.01
rotor_torque: 0.0                  # N m
