"""Reading the user's input files (case, tables, ecosystem files)."""
