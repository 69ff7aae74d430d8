"""Model seams (Reasoning-VLM, Pointing-VLM), their backends, prompts and reply parsing."""
