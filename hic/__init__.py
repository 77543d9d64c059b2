"""hic: hybrid impedance control for free and contact motion, on Pinocchio."""
