"""ROSCO DISCON.IN support: the sign convention between fowt-tune and ROSCO lives here."""
