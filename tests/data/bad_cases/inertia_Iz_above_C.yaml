spacecraft: {A: 600.0, C: 1000.0, I_r: 200.0, K_y: 523.0, L: 1.5}
tip: 
  inertia: [26.5, 21.2, 1200.0]
initial: {omega: [0.1, 0.0, 0.15], omega_s: 50.0, alpha: 0.1, alpha_dot: 0.0}
epsilon: 0.01
rotor_torque: 0.0
