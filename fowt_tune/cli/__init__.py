"""The fowt-tune command line: one thin module per command."""
