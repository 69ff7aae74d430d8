"""Tree factories: the NavA3 tree and its ablation variants (docs/tree.md)."""
