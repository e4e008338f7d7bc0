"""Physics of the reduced-order model: plant, closed loop, laws, modes, stability, zeros
(no I/O)."""
