"""Mission assembly: the context the leaves share, the runner, the simulated and robot front-ends."""
