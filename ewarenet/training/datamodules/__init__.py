"""LightningDataModules: records -> leak-free splits -> batches."""
