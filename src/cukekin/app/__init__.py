"""Application code on the public API: the command line, the demo, the quick benchmark.

Nothing in the library imports this package.
"""
