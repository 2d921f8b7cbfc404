"""Pure CasADi symbolics of the HGV attitude-control problem.

Nothing in this package performs I/O beyond reading the vehicle data files shipped beside it,
and nothing compiles: ``codegen`` turns these expressions into C, ``runtime`` drives them.
"""
