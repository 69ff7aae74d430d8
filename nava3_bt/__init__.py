"""NavA3-BT: the NavA3 global-then-local object search as a py_trees robot executive."""

__version__ = "0.1.0"
