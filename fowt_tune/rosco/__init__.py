"""ROSCO DISCON.IN: layout, writer, reader, check, verify, runner (issue 15 layout)."""
