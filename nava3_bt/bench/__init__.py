"""`nava3 bench`: the paper's evaluation protocol in simulation."""
