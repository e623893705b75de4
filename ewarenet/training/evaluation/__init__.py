"""Scoring trained runs (evaluate.py's work): ``runs`` re-evaluates a run from its files, ``emotion``
scores emotion models beyond their test split (windows, other sets), ``tables`` aggregates rows
into ``table.md`` / ``table.csv`` and their figures."""
