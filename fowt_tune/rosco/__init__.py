"""ROSCO 2.10 DISCON.IN: parameter layout, writer, check, verification, runner (the reader
is :mod:`fowt_tune.readers.discon`)."""
