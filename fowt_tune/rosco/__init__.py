"""ROSCO 2.10 DISCON.IN: parameter layout, writer, reader, check, verification, runner."""
