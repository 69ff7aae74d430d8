"""Seeing the tree: static views and exports, the live view, recorded runs, run reports."""
