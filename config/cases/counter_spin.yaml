# The paper's craft (Eq 62, Eq 63 tip) with its platform spinning at 5 rad/s and the rotor
# spinning against it, so that |H| = 0.4 A omega_z: the platform spins faster than H/A and
# an energy sink on it makes the nutation grow (the energy-sink criterion).
name: counter_spin
spacecraft: {A: 600.0, C: 1000.0, I_r: 200.0, K_y: 523.0, L: 1.5}   # kg m^2, N m/rad, m
tip:
  inertia: [26.5, 21.2, 21.2]      # Ix, Iy, Iz about the tip's centre of mass, kg m^2
initial: {omega: [0.0, 0.0, 5.0], omega_s: -24.0, alpha: 0.0, alpha_dot: 0.0}   # rad/s, rad
epsilon: 0.01
rotor_torque: 0.0                  # N m (the maneuvers set torque and damping from the config)
