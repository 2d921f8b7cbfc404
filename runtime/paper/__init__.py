"""The paper as a yardstick.

- ``reference``: its reported Section 4 numbers (Table 2 is the shipped ``nominal`` scenario).
- ``compare``: the three cases flown and the report beside the paper's numbers, a reason per row.
"""
