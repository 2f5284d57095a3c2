"""Scoring shared by every method: the one scorer of SPEC §3 (``score.py``) and comparisons."""
