"""``python -m fowt_tune`` runs the fowt-tune command line."""

from .cli.entry import run

run()
