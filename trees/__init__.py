"""Tree factories: the NavA3 tree and its ablation variants (see the tree issue)."""
