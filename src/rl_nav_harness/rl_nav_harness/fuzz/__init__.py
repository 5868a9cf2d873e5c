"""Hostile input for every node: the cases (cases.py) and the harness that sends them."""
