"""Top-down views: occupancy grids, rendered top-down images, annotated global views, map directories."""
