"""thunnus: compliant-body robotic fish, modelled, simulated and measured."""
