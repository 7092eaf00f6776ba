"""PDDL export of MORT instances (lifted and grounded encodings), safe names, and plan import.

See docs/pddl.md for both encodings and why each is equivalent to the rule book.
"""
