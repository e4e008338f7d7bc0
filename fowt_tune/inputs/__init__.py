"""Reading and validating user inputs: case and study files, tables, units, linearizations."""
