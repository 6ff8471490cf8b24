"""The 6-UPS Gough–Stewart platform: contract model and numpy model."""
