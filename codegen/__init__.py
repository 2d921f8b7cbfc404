"""Code generation: the only package that calls CasADi's code generator and the C compiler."""
