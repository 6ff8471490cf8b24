"""Optimisers: multi-objective Bees Algorithm, NSGA-II, epsilon-constraint IPOPT."""
