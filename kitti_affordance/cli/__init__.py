"""Command-line entry points: one module per command of SPEC §5, each with ``main(argv)``.

``tools/<name>.py`` and the installed console scripts both call these ``main`` functions;
each parses its arguments and calls one package function.
"""
