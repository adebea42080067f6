"""The PX4-style parameter table and the store of its values."""
