"""Files written by fowt-tune: atomic writes, the report, the figures."""
