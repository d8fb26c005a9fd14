# Spin-up of the paper's craft (Eq 62 with the tip of Eq 63): the rotor torque of Eq 10,
# here not zero, raises the rotor's axial momentum; the beam dissipates through c_y.
name: spinup_paper
spacecraft: {A: 600.0, C: 1000.0, I_r: 200.0, K_y: 523.0, L: 1.5, c_y: 0.5}   # kg m^2, N m/rad, m, N m s/rad
tip:
  inertia: [26.5, 21.2, 21.2]      # Ix, Iy, Iz about the tip's centre of mass, kg m^2
initial: {omega: [0.1, 0.0, 0.15], omega_s: 50.0, alpha: 0.1, alpha_dot: 0.0}   # rad/s, rad/s, rad, rad/s
epsilon: 0.01
rotor_torque: {value: 5.0, until: 100.0}   # N m while t < until [s], then 0
