"""Studies built on the model and the closed form: parameter sweeps over the tip shape,
integrator validation and comparisons, pointing (nutation) measures."""
