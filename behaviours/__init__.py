"""py_trees leaves of the NavA3 tree, one module per concern (see the tree issue)."""
