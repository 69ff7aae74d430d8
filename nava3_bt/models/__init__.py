"""Model seams (Reasoning-VLM, Pointing-VLM), their offline defaults, parsing and the executor."""
