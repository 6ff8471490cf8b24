"""The 6-RUS Hexa: design, symbolic model, numpy model, contract form and the paper's data."""
