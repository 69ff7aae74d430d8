"""py_trees leaves of the NavA3 tree, one module per concern (docs/tree.md)."""
