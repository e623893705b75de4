"""LightningModules: training loops, metrics and logging around the plain models."""
