"""Rotor aerodynamics on a Cp/Ct/Cq surface: the steady schedule and its derivatives."""
