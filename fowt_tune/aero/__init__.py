"""Rotor aerodynamics: the Cp/Ct/Cq file reader and the steady schedule with its derivatives."""
